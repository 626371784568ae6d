//! A truncated or corrupt binary file is an error naming the section and what was expected,
//! never a panic nor an allocation sized by a corrupt count.
//!
//! This test binary counts the largest allocation it makes: no input here may make the reader
//! ask for more than `MAX_ALLOCATION`, whatever the counts in it say.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::{TinyOffsets, sample_mesh, tiny_binary, tiny_mesh, to_binary};
use msh::{DataFilter, MshError, ReadOptions};

struct Largest;

static LARGEST: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to the system allocator unchanged; only sizes are recorded.
unsafe impl GlobalAlloc for Largest {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded as received.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded as received.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        // SAFETY: forwarded as received.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded as received.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Largest = Largest;

/// Far more than the files here need (a few kB), far less than any corrupt count asks for.
const MAX_ALLOCATION: usize = 1 << 24;

fn assert_no_huge_allocation() {
    let largest = LARGEST.load(Ordering::Relaxed);
    assert!(largest < MAX_ALLOCATION, "an allocation of {largest} bytes");
}

/// The sample mesh in binary with a skipped section after it.
fn small_file() -> Vec<u8> {
    let mut bytes = to_binary(&sample_mesh());
    bytes.extend_from_slice(b"$Comments\nskipped, with $Nodes inside\n$EndComments\n");
    bytes
}

/// A section of a file: its name, where its header line starts, where its content starts (after
/// the header line) and where its `$End` line starts.
#[derive(Debug)]
struct Section {
    name: String,
    header: usize,
    content: usize,
    end: usize,
}

/// The sections of a file that [`small_file`] wrote (none of its binary parts holds the bytes
/// `\n$End`, which the test checks).
fn sections(bytes: &[u8]) -> Vec<Section> {
    let mut out = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let header_end = at + bytes[at..].iter().position(|&b| b == b'\n').unwrap();
        let name = String::from_utf8(bytes[at..header_end].to_vec()).unwrap();
        let end_line = format!("\n$End{}\n", &name[1..]);
        let end = header_end + find(&bytes[header_end..], end_line.as_bytes()).unwrap() + 1;
        out.push(Section { name, header: at, content: header_end + 1, end });
        at = end + end_line.len() - 1;
    }
    out
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

#[test]
fn every_byte_prefix_is_an_error_naming_its_section_unless_it_is_a_complete_file() {
    let bytes = small_file();
    let sections = sections(&bytes);
    let names: Vec<&str> = sections.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "$MeshFormat",
            "$PhysicalNames",
            "$Entities",
            "$Nodes",
            "$Elements",
            "$NodeData",
            "$NodeData",
            "$ElementData",
            "$ElementData",
            "$ElementData",
            "$Comments"
        ]
    );
    for s in &sections {
        assert_eq!(find(&bytes[s.content..s.end], b"\n$End"), None, "{} holds \\n$End", s.name);
    }
    let mut complete = 0;
    for n in 0..=bytes.len() {
        let prefix = &bytes[..n];
        // Where the cut falls: the last section that starts before it.
        let s = sections.iter().rev().find(|s| s.header < n);
        let end_of = |s: &Section| s.end + "$End".len() + s.name.len() - 1;
        let is_complete = n == 0 || sections.iter().any(|s| n == end_of(s) || n == end_of(s) + 1);
        let result = msh::read_bytes(prefix);
        if is_complete && n > 0 {
            let mesh = result.unwrap_or_else(|e| panic!("prefix of {n} bytes ends a section but: {e}"));
            mesh.validate().unwrap();
            complete += 1;
            continue;
        }
        let e = match result {
            Ok(_) => panic!("prefix of {n} bytes was accepted"),
            Err(e) => e,
        };
        let Some(s) = s else { continue };
        // The format line is text: errors there name the line.
        if s.name == "$MeshFormat" && n < "$MeshFormat\n4.1 1 8".len() {
            assert!(matches!(e, MshError::UnexpectedEof { .. } | MshError::Syntax { .. }), "{n}: {e:?}");
            continue;
        }
        match &e {
            MshError::BinaryEof { section, offset, left, .. } => {
                assert!(s.name.starts_with(section.as_str()), "prefix of {n} bytes, in {}: {e}", s.name);
                assert_eq!(offset + left, n, "{e}");
                if n >= s.content && n < s.end {
                    assert_eq!(section, &s.name, "a cut inside the content of {}: {e}", s.name);
                }
            }
            // A cut inside an `$End` line, or inside a text line (a count cut short).
            MshError::BinarySyntax { section, offset, .. } => {
                assert_eq!(section, &s.name, "prefix of {n} bytes: {e}");
                assert!(*offset < n, "{e}");
            }
            _ => panic!("prefix of {n} bytes, in {}: {e:?}", s.name),
        }
    }
    // Each section ends a complete file twice: after its `$End` line and after the `\n`.
    assert_eq!(complete, 2 * sections.len());
    assert_no_huge_allocation();
}

#[test]
fn truncation_at_each_section_boundary_names_the_section_and_what_is_missing() {
    let bytes = small_file();
    for s in sections(&bytes) {
        if s.name == "$MeshFormat" {
            continue;
        }
        // Just after the header line: the section's first field is missing.
        let e = msh::read_bytes(&bytes[..s.content]).unwrap_err();
        let expected = match s.name.as_str() {
            "$PhysicalNames" | "$NodeData" | "$ElementData" => "a line of text",
            "$Entities" => "the number of points (a size_t, 8 bytes)",
            "$Nodes" | "$Elements" => "the number of entity blocks (a size_t, 8 bytes)",
            _ => "$EndComments",
        };
        assert_eq!(
            e.to_string(),
            format!("unexpected end of file in {} (byte {}): expected {expected}, 0 bytes left", s.name, s.content)
        );
        // Just before its `$End` line: the binary part ends but its end line is missing.
        let e = msh::read_bytes(&bytes[..s.end]).unwrap_err();
        assert!(matches!(&e, MshError::BinaryEof { section, .. } if *section == s.name), "{e}");
    }
}

/// Overwrites the `size_t` at `at` (little-endian files: the writer's order on x86).
fn with_size(bytes: &[u8], at: usize, v: u64) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[at..at + 8].copy_from_slice(&v.to_ne_bytes());
    b
}

#[test]
fn corrupt_counts_are_errors_without_allocating_them() {
    let (f, o) = tiny_binary(cfg!(target_endian = "big"), 8);
    let bytes = f.bytes;
    let counts = [
        o.entity_count,
        o.entity_count + 8,
        o.physical_tag_count,
        o.physical_tag_count + 12,
        o.node_header,
        o.node_header + 8,
        o.node_count,
        o.element_header,
        o.element_header + 8,
        o.element_count,
    ];
    for at in counts {
        for v in [u64::MAX, 1 << 62, 1 << 40, 1 << 33, bytes.len() as u64, 3] {
            let e = match msh::read_bytes(&with_size(&bytes, at, v)) {
                Ok(_) => panic!("a count of {v} at byte {at} was accepted"),
                Err(e) => e,
            };
            assert!(matches!(e, MshError::BinaryEof { .. } | MshError::BinarySyntax { .. }), "{e:?}");
        }
    }
    // A count that the rest of the file could hold, but that the blocks do not add up to.
    let e = msh::read_bytes(&with_size(&bytes, o.node_header + 8, 1)).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("$Nodes, byte {}: expected 1 nodes in the blocks, as the $Nodes header says, found 2", o.node_header)
    );
    let e = msh::read_bytes(&with_size(&bytes, o.node_count, 1 << 40)).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "unexpected end of file in $Nodes (byte {}): expected 1099511627776 node tags (8 bytes each), {} bytes left",
            o.node_tag,
            bytes.len() - o.node_tag
        )
    );

    // The counts of a data block are text; huge ones fail the same way.
    let text = |from: &str, to: &str| {
        let i = find(&bytes, from.as_bytes()).unwrap();
        let mut b = bytes[..i].to_vec();
        b.extend_from_slice(to.as_bytes());
        b.extend_from_slice(&bytes[i + from.len()..]);
        msh::read_bytes(&b).unwrap_err()
    };
    let max = u64::MAX;
    for (from, to) in [
        ("\n2\n1\n2\n", format!("\n2\n1\n{max}\n")),
        ("\n2\n1\n2\n", format!("\n2\n{max}\n2\n")),
        ("\n2\n1\n2\n", format!("\n2\n{}\n2\n", 1u64 << 61)),
        ("\n2\n1\n2\n", format!("\n2\n{}\n{}\n", 1u64 << 32, 1u64 << 32)),
        ("$PhysicalNames\n1\n", format!("$PhysicalNames\n{max}\n")),
        ("$NodeData\n1\n", format!("$NodeData\n{max}\n")),
    ] {
        let e = text(from, &to);
        assert!(matches!(e, MshError::BinaryEof { .. } | MshError::BinarySyntax { .. }), "{to:?}: {e:?}");
    }
    assert_no_huge_allocation();
}

#[test]
fn a_skipped_block_whose_count_exceeds_the_bytes_left_is_an_error_without_allocating_it() {
    let (f, o) = tiny_binary(cfg!(target_endian = "big"), 8);
    let bytes = f.bytes;
    // The integer tags of block `u`: 3 of them, step 2, 1 component, 2 entries.
    let tags = find(&bytes, b"\n3\n2\n1\n2\n").unwrap();
    let with_tags = |components: u64, count: u64| {
        let to = format!("\n3\n2\n{components}\n{count}\n");
        let b = [&bytes[..tags], to.as_bytes(), &bytes[tags + "\n3\n2\n1\n2\n".len()..]].concat();
        let shift = b.len() - bytes.len();
        (b, o.data_tag + shift)
    };
    let skip = [ReadOptions { data: DataFilter::None }, ReadOptions { data: DataFilter::Only(&["v"]) }];
    for options in &skip {
        let mesh = msh::read_bytes_with(&bytes, options).unwrap();
        assert_eq!(mesh, msh::Mesh { node_data: vec![], ..tiny_mesh() });

        // 2 entries of 12 bytes, then `\n$EndNodeData\n` (14 bytes): room for 3 entries but not 4.
        let (b, at) = with_tags(1, 4);
        let e = msh::read_bytes_with(&b, options).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "unexpected end of file in $NodeData (byte {at}): expected 4 entries of an int tag and 1 doubles (12 \
                 bytes each), 38 bytes left"
            )
        );
        for (components, count) in [(1, 5), (1, 1 << 40), (1, u64::MAX / 12), (1, u64::MAX), (1 << 61, 2), (9, 2)] {
            let (b, at) = with_tags(components, count);
            match msh::read_bytes_with(&b, options) {
                Err(MshError::BinaryEof { section, offset, left, .. }) => {
                    assert_eq!((section.as_str(), offset, left), ("$NodeData", at, b.len() - at), "{count}");
                }
                other => panic!("{components} components, {count} entries: {other:?}"),
            }
            assert!(matches!(msh::data_index(&b), Err(MshError::BinaryEof { .. })));
        }
        // Room for the entries declared, but then no `$EndNodeData`: the count is wrong too.
        for count in [1, 3] {
            let (b, _) = with_tags(1, count);
            match msh::read_bytes_with(&b, options) {
                Err(MshError::BinarySyntax { section, expected, .. }) => {
                    assert_eq!(section, "$NodeData");
                    assert!(expected == "$EndNodeData" || expected == "a line of text (UTF-8)", "{expected}");
                }
                other => panic!("{count} entries: {other:?}"),
            }
        }
    }
    assert_no_huge_allocation();
}

/// The tiny file with the `int` at `at` replaced.
fn with_int(at: usize, v: i32) -> Result<msh::Mesh, MshError> {
    let (f, _) = tiny_binary(cfg!(target_endian = "big"), 8);
    let mut b = f.bytes;
    b[at..at + 4].copy_from_slice(&v.to_ne_bytes());
    msh::read_bytes(&b)
}

#[test]
fn messages_name_the_section_the_byte_and_what_was_expected() {
    let (f, o): (_, TinyOffsets) = tiny_binary(cfg!(target_endian = "big"), 8);
    let bytes = f.bytes;
    let message = |r: Result<msh::Mesh, MshError>| r.unwrap_err().to_string();

    assert_eq!(
        message(with_int(o.one, 2)),
        format!(
            "$MeshFormat, byte {}: expected the integer 1 that gives the byte order, found bytes {:02x?}",
            o.one,
            2i32.to_ne_bytes()
        )
    );
    assert_eq!(
        message(with_int(o.node_dim, 7)),
        format!("$Nodes, byte {}: expected an entity dimension (0 to 3), found 7", o.node_dim)
    );
    assert_eq!(
        message(with_int(o.node_parametric, 2)),
        format!("$Nodes, byte {}: expected parametric 0 or 1, found 2", o.node_parametric)
    );
    assert_eq!(
        message(msh::read_bytes(&with_size(&bytes, o.node_tag + 8, 0))),
        format!("$Nodes, byte {}: expected a node tag (an integer >= 1), found 0", o.node_tag + 8)
    );
    assert_eq!(
        message(with_int(o.element_type, 99)),
        format!(
            "$Elements, byte {}: expected an element type whose node count this reader knows (a binary file does not \
             give it), found 99",
            o.element_type
        )
    );
    assert_eq!(
        message(msh::read_bytes(&with_size(&bytes, o.element_node, 0))),
        format!("$Elements, byte {}: expected a node tag (an integer from 1 to 4294967295), found 0", o.element_node)
    );
    // An element holds its node tags as u32.
    assert_eq!(
        message(msh::read_bytes(&with_size(&bytes, o.element_node, 1 << 32))),
        format!(
            "$Elements, byte {}: expected a node tag (an integer from 1 to 4294967295), found 4294967296",
            o.element_node
        )
    );
    assert_eq!(
        message(with_int(o.data_tag + 12, -1)),
        format!("$NodeData, byte {}: expected a node tag (an integer >= 1), found -1", o.data_tag + 12)
    );

    // Text lines: named by the byte where they start.
    let name = find(&bytes, b"1 1 \"bond\"").unwrap();
    let mut b = bytes.clone();
    b[name + 5] = 0xff;
    assert_eq!(
        message(msh::read_bytes(&b)),
        format!("$PhysicalNames, byte {name}: expected a line of text (UTF-8), found '1 1 \"\u{fffd}ond\"'")
    );
    let mut b = bytes.clone();
    b.splice(name..name + 1, *b"9");
    assert_eq!(
        message(msh::read_bytes(&b)),
        format!("$PhysicalNames, byte {name}: expected an entity dimension (0 to 3), found '9'")
    );
    let end = find(&bytes, b"$EndNodes").unwrap();
    let mut b = bytes.clone();
    b[end + 4] = b'X';
    assert_eq!(message(msh::read_bytes(&b)), format!("$Nodes, byte {end}: expected $EndNodes, found '$EndXodes'"));
    let mut b = bytes.clone();
    b.extend_from_slice(b"stray\n");
    assert_eq!(
        message(msh::read_bytes(&b)),
        format!("after $NodeData, byte {}: expected a section header such as $Nodes, found 'stray'", bytes.len())
    );
    let mut b = bytes.clone();
    b.extend_from_slice(b"$Periodic\n\x01\x02");
    assert_eq!(
        message(msh::read_bytes(&b)),
        format!("unexpected end of file in $Periodic (byte {}): expected $EndPeriodic, 0 bytes left", b.len())
    );
}

/// A small random generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

#[test]
fn corrupted_files_read_without_panic() {
    let bytes = small_file();
    let mut rng = Rng(0x0123_4567_89ab_cdef);
    let specials: [u64; 6] = [0, 1, u64::MAX, 1 << 31, 1 << 63, u32::MAX as u64];
    for _ in 0..20_000 {
        let mut b = bytes.clone();
        for _ in 0..1 + rng.below(3) {
            if b.is_empty() {
                break;
            }
            let at = rng.below(b.len());
            match rng.below(6) {
                0 => b[at] = rng.next() as u8,
                1 => b[at] ^= 1 << rng.below(8),
                2 if at + 8 <= b.len() => {
                    let v = specials[rng.below(specials.len())];
                    b[at..at + 8].copy_from_slice(&v.to_ne_bytes());
                }
                3 => {
                    let to = (at + 1 + rng.below(16)).min(b.len());
                    b.drain(at..to);
                }
                4 => {
                    let to = (at + 1 + rng.below(16)).min(b.len());
                    let copy = b[at..to].to_vec();
                    b.splice(at..at, copy);
                }
                _ => b.truncate(at),
            }
        }
        let _ = msh::read_bytes(&b);
        // Stepping over blocks, or over the mesh, must be as robust.
        let _ = msh::read_bytes_with(&b, &ReadOptions { data: DataFilter::Only(&["displacement", "state"]) });
        let _ = msh::data_index(&b);
    }
    assert_no_huge_allocation();
}
