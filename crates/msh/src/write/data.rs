//! The data blocks: [`Out::data`] writes one `$NodeData` or `$ElementData` block, its tags
//! (name, time, step, components, count) as text lines in both formats, then its entries as
//! text lines (ASCII) or as an `int` tag and `double` values each (binary).

use std::io::{self, Write};

use super::Format;
use super::out::Out;
use crate::{DataBlock, DataSection};

impl<W: Write> Out<W> {
    pub(super) fn data(&mut self, section: DataSection, block: &DataBlock, format: Format) -> io::Result<()> {
        let head = DataHead { name: &block.name, time: block.time, step: block.step, components: block.components };
        let entries = block.tags.iter().zip(block.values.chunks_exact(block.components));
        self.data_entries(section, &head, block.tags.len(), entries, format)
    }

    /// One block of `count` entries from `entries`, each a tag and `head.components` values;
    /// an entry that breaks that, or a tag that is 0 (or above `i32::MAX` in binary), is an
    /// `InvalidInput` error.
    pub(super) fn data_entries<V: AsRef<[f64]>>(
        &mut self,
        section: DataSection,
        head: &DataHead,
        count: usize,
        entries: impl Iterator<Item = (usize, V)>,
        format: Format,
    ) -> io::Result<()> {
        let name = section.name();
        self.str("$");
        self.str(name);
        self.str("\n1\n\"");
        self.str(head.name);
        self.str("\"\n1\n");
        self.float(head.time);
        self.str("\n3\n");
        self.int(head.step);
        self.newline()?;
        self.uint(head.components as u64);
        self.newline()?;
        self.uint(count as u64);
        self.newline()?;
        let mut written = 0;
        for (tag, values) in entries {
            let values = values.as_ref();
            let tag_ok = tag != 0 && (format == Format::Ascii || i32::try_from(tag).is_ok());
            if !tag_ok || values.len() != head.components {
                return Err(invalid(format!(
                    "data block {:?}: entry with tag {tag} and {} values ({} components)",
                    head.name,
                    values.len(),
                    head.components
                )));
            }
            match format {
                Format::Ascii => {
                    self.uint(tag as u64);
                    for &v in values {
                        self.space();
                        self.float(v);
                    }
                    self.newline()?;
                }
                Format::Binary => {
                    self.bin_int(tag as i32);
                    for &v in values {
                        self.bin_double(v);
                    }
                    self.maybe_flush()?;
                }
            }
            written += 1;
        }
        if written != count {
            return Err(invalid(format!("data block {:?}: {written} entries, {count} announced", head.name)));
        }
        if format == Format::Binary {
            self.buf.push(b'\n');
        }
        self.str("$End");
        self.str(name);
        self.newline()
    }
}

/// What a data block says before its entries (see [`crate::DataBlock`]).
pub struct DataHead<'a> {
    pub name: &'a str,
    pub time: f64,
    pub step: i64,
    pub components: usize,
}

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}
