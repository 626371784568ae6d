//! `$Elements` in ASCII: [`read_elements`] reads the entity blocks, each element with its tag
//! and node tags, checks the node count against the element type where
//! [`nodes_per_element`] knows it, and checks the total against the section's header.

use super::lines::{Lines, expect_end};
use super::tokens::{count_error, dim, exactly, num, parse_node_tag, parse_tag, syntax};
use crate::model::nodes_per_element;
use crate::{Element, MshError, NodeTags};

pub(super) fn read_elements(lines: &mut Lines, elements: &mut Vec<Element>) -> Result<(), MshError> {
    const S: &str = "$Elements";
    let text = lines.require(S)?;
    let header_line = lines.line;
    let [blocks, total, min, max] = exactly::<4>(
        text,
        header_line,
        "numbers in the $Elements header (numEntityBlocks numElements minElementTag maxElementTag)",
    )?;
    let blocks: usize = num(blocks, header_line, "a number of entity blocks")?;
    let total: usize = num(total, header_line, "a number of elements")?;
    let _: usize = num(min, header_line, "a minimum element tag")?;
    let _: usize = num(max, header_line, "a maximum element tag")?;
    // An element takes at least 4 bytes: "t n\n".
    elements.reserve(total.min(lines.bytes_left() / 4));
    let mut read = 0usize;
    for _ in 0..blocks {
        let text = lines.require(S)?;
        let line = lines.line;
        let [d, t, ty, n] = exactly::<4>(
            text,
            line,
            "numbers in an element block header (entityDim entityTag elementType numElementsInBlock)",
        )?;
        let entity_dim = dim(d, line)?;
        let entity_tag: i32 = num(t, line, "an entity tag")?;
        let element_type: i32 = num(ty, line, "an element type")?;
        let count: usize = num(n, line, "a number of elements in the block")?;
        let per_element = nodes_per_element(element_type);
        for _ in 0..count {
            let text = lines.require(S)?;
            let line = lines.line;
            let mut tokens = text.split_ascii_whitespace();
            // A line from `Lines` is never blank, so it has a first token.
            let tag = parse_tag(tokens.next().unwrap_or(""), line, "an element tag")?;
            let mut nodes = NodeTags::with_capacity(per_element.unwrap_or(4));
            for token in tokens {
                nodes.push(parse_node_tag(token, line)?);
            }
            match per_element {
                Some(n) if n != nodes.len() => {
                    let what = format!("node tags after the tag of an element of type {element_type}");
                    return Err(count_error(line, n, &what, nodes.len()));
                }
                None if nodes.is_empty() => {
                    return Err(syntax(line, "node tags after the element tag", "none"));
                }
                _ => {}
            }
            elements.push(Element { tag, element_type, entity_dim, entity_tag, nodes });
        }
        read += count;
    }
    if read != total {
        return Err(syntax(
            header_line,
            format!("{total} elements in the blocks, as the $Elements header says"),
            read.to_string(),
        ));
    }
    expect_end(lines, S)
}
