//! The data blocks: [`Out::data`] writes one `$NodeData` or `$ElementData` block, its tags
//! (name, time, step, components, count) as text lines in both formats, then its entries as
//! text lines (ASCII) or as an `int` tag and `double` values each (binary).

use std::io::{self, Write};

use super::Format;
use super::out::Out;
use crate::{DataBlock, DataSection};

impl<W: Write> Out<W> {
    pub(super) fn data(&mut self, section: DataSection, block: &DataBlock, format: Format) -> io::Result<()> {
        let name = section.name();
        self.str("$");
        self.str(name);
        self.str("\n1\n\"");
        self.str(&block.name);
        self.str("\"\n1\n");
        self.float(block.time);
        self.str("\n3\n");
        self.int(block.step);
        self.newline()?;
        self.uint(block.components as u64);
        self.newline()?;
        self.uint(block.tags.len() as u64);
        self.newline()?;
        let entries = block.tags.iter().zip(block.values.chunks_exact(block.components));
        match format {
            Format::Ascii => {
                for (tag, values) in entries {
                    self.uint(*tag as u64);
                    for &v in values {
                        self.space();
                        self.float(v);
                    }
                    self.newline()?;
                }
            }
            Format::Binary => {
                for (&tag, values) in entries {
                    // `check_block` made sure that the tag fits.
                    self.bin_int(tag as i32);
                    for &v in values {
                        self.bin_double(v);
                    }
                    self.maybe_flush()?;
                }
                self.buf.push(b'\n');
            }
        }
        self.str("$End");
        self.str(name);
        self.newline()
    }
}
