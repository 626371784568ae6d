//! `read_from` reads an ASCII file one section at a time: it must give exactly what
//! `read_bytes` gives on the same bytes, the mesh and every error with the line it names.

mod common;

use common::{assert_bit_equal, sample_mesh, small_file, to_binary};
use msh::{DataFilter, ReadOptions};

/// Both readers on `bytes` with `options`: the same mesh, bit for bit, or the same error.
fn same(bytes: &[u8], options: &ReadOptions, what: &str) {
    let whole = msh::read_bytes_with(bytes, options);
    let by_section = msh::read_from_with(bytes, options);
    match (whole, by_section) {
        (Ok(a), Ok(b)) => assert_bit_equal(&a, &b),
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}"),
        (a, b) => panic!("{what}: read_bytes gives {a:?}, read_from {b:?}"),
    }
}

/// [`small_file`] ending with blank lines, which the line counts must pass over alike.
fn with_sections() -> String {
    small_file() + "\n  \n"
}

#[test]
fn every_prefix_of_a_file_reads_alike_by_section() {
    let text = with_sections();
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let only = ["state"];
    for options in [ReadOptions::default(), ReadOptions { data: DataFilter::Only(&only) }] {
        for n in 0..=lines.len() {
            same(lines[..n].concat().as_bytes(), &options, &format!("prefix of {n} lines"));
        }
    }
}

#[test]
fn a_damaged_line_reads_alike_by_section() {
    let text = with_sections();
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    for (k, bad) in [(3, "x y z\n"), (7, "$EndNodes\n"), (12, "\n"), (20, "$Elements\n")] {
        for at in (k..lines.len()).step_by(9) {
            let mut damaged: Vec<&str> = lines.clone();
            damaged[at] = bad;
            same(damaged.concat().as_bytes(), &ReadOptions::default(), &format!("line {at} replaced by {bad:?}"));
        }
    }
    let mut bytes = text.into_bytes();
    let at = bytes.len() / 2;
    bytes[at] = 0xff;
    same(&bytes, &ReadOptions::default(), "a byte that is not UTF-8");
}

#[test]
fn binary_files_and_the_golden_files_read_alike() {
    same(&to_binary(&sample_mesh()), &ReadOptions::default(), "binary");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/golden");
    let mut seen = 0;
    for dir in std::fs::read_dir(&root).unwrap() {
        for f in std::fs::read_dir(dir.unwrap().path()).unwrap() {
            let path = f.unwrap().path();
            if path.extension().is_some_and(|e| e == "msh") {
                let bytes = std::fs::read(&path).unwrap();
                let by_section = msh::read_from(std::fs::File::open(&path).unwrap()).unwrap();
                assert_bit_equal(&msh::read_bytes(&bytes).unwrap(), &by_section);
                seen += 1;
            }
        }
    }
    assert!(seen >= 4, "{seen} golden files");
}
