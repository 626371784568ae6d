//! The tokens of a line and the errors about them: [`At`] (where a problem is, a line or a
//! byte of a binary section), [`syntax`] and [`count_error`] (the error saying what was
//! expected and what was found, [`quote`]d), and the parsers of one token ([`num`],
//! [`parse_tag`], [`dim`]), of a line holding one number ([`one`]) or exactly `N` tokens
//! ([`exactly`]), of a record of variable length ([`Fields`]), and of quoted names
//! ([`unquote`], [`split_first`]).

use std::str::{FromStr, SplitAsciiWhitespace};

use crate::MshError;

/// Where a problem is: a line of an ASCII file, or a byte of a section of a binary one.
#[derive(Debug, Clone, Copy)]
pub(crate) enum At {
    /// 1-based line number.
    Line(usize),
    /// 0-based byte offset, in `section`.
    Byte { section: &'static str, offset: usize },
}

impl From<usize> for At {
    fn from(line: usize) -> Self {
        At::Line(line)
    }
}

pub(crate) fn syntax(at: impl Into<At>, expected: impl Into<String>, found: impl Into<String>) -> MshError {
    let (expected, found) = (expected.into(), found.into());
    match at.into() {
        At::Line(line) => MshError::Syntax { line, expected, found },
        At::Byte { section, offset } => MshError::BinarySyntax { section: section.into(), offset, expected, found },
    }
}

/// A token or line as an error message shows it: quoted, and cut if long.
pub(crate) fn quote(text: &str) -> String {
    const MAX: usize = 60;
    match text.char_indices().nth(MAX) {
        Some((cut, _)) => format!("'{}...'", &text[..cut]),
        None => format!("'{text}'"),
    }
}

/// `expected N {what}, found {found}`.
pub(super) fn count_error(at: impl Into<At>, expected: usize, what: &str, found: usize) -> MshError {
    syntax(at, format!("{expected} {what}"), found.to_string())
}

/// Parses one token.
pub(super) fn num<T: FromStr>(token: &str, at: impl Into<At>, what: &str) -> Result<T, MshError> {
    token.parse().map_err(|_| syntax(at, what, quote(token)))
}

/// Parses a node or element tag: an integer >= 1.
pub(super) fn parse_tag(token: &str, line: usize, what: &str) -> Result<usize, MshError> {
    match token.parse::<usize>() {
        Ok(t) if t >= 1 => Ok(t),
        _ => Err(syntax(line, format!("{what} (an integer >= 1)"), quote(token))),
    }
}

/// Parses an element's node tag: 1 to `u32::MAX` (elements hold their node tags as `u32`).
pub(super) fn parse_node_tag(token: &str, line: usize) -> Result<u32, MshError> {
    match token.parse::<u32>() {
        Ok(t) if t >= 1 => Ok(t),
        _ => Err(syntax(line, format!("a node tag (an integer from 1 to {})", u32::MAX), quote(token))),
    }
}

/// Parses an entity dimension: 0 to 3.
pub(super) fn dim(token: &str, at: impl Into<At>) -> Result<i32, MshError> {
    match token.parse::<i32>() {
        Ok(d) if (0..=3).contains(&d) => Ok(d),
        _ => Err(syntax(at, "an entity dimension (0 to 3)", quote(token))),
    }
}

/// Parses a line that holds a single number.
pub(super) fn one<T: FromStr>(text: &str, at: impl Into<At>, what: &str) -> Result<T, MshError> {
    let at = at.into();
    if text.contains(|c: char| c.is_ascii_whitespace()) {
        return Err(syntax(at, format!("{what} alone on the line"), quote(text)));
    }
    num(text, at, what)
}

/// Splits a line into exactly `N` tokens.
pub(super) fn exactly<'a, const N: usize>(
    text: &'a str,
    at: impl Into<At>,
    what: &str,
) -> Result<[&'a str; N], MshError> {
    let at = at.into();
    let mut tokens = text.split_ascii_whitespace();
    let mut out = [""; N];
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = tokens.next().ok_or_else(|| count_error(at, N, what, i))?;
    }
    match tokens.count() {
        0 => Ok(out),
        extra => Err(count_error(at, N, what, N + extra)),
    }
}

/// The tokens of a record of variable length, parsed one after the other.
pub(super) struct Fields<'a> {
    tokens: SplitAsciiWhitespace<'a>,
    line: usize,
}

impl<'a> Fields<'a> {
    pub(super) fn new(text: &'a str, line: usize) -> Self {
        Fields { tokens: text.split_ascii_whitespace(), line }
    }

    pub(super) fn next<T: FromStr>(&mut self, what: &str) -> Result<T, MshError> {
        match self.tokens.next() {
            Some(token) => num(token, self.line, what),
            None => Err(syntax(self.line, what, "the end of the line")),
        }
    }

    /// Checks that nothing follows the record.
    pub(super) fn end(mut self, record: &str) -> Result<(), MshError> {
        match self.tokens.next() {
            Some(token) => Err(syntax(self.line, format!("the end of the line after {record}"), quote(token))),
            None => Ok(()),
        }
    }
}

/// The text between the quotes of `"name"`, or the whole text when it is not quoted.
pub(super) fn unquote(text: &str) -> &str {
    match text.strip_prefix('"').and_then(|t| t.strip_suffix('"')) {
        Some(inner) => inner,
        None => text,
    }
}

/// The first token of `text` and the rest, both without surrounding whitespace.
pub(super) fn split_first(text: &str) -> (&str, &str) {
    let text = text.trim_ascii();
    match text.find(|c: char| c.is_ascii_whitespace()) {
        Some(i) => (&text[..i], text[i..].trim_ascii()),
        None => (text, ""),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quote_cuts_long_text_on_a_char_boundary() {
        assert_eq!(quote("abc"), "'abc'");
        let long = "é".repeat(100);
        assert_eq!(quote(&long), format!("'{}...'", "é".repeat(60)));
    }

    #[test]
    fn exactly_counts_tokens() {
        assert_eq!(exactly::<2>(" a  b ", 3, "x").unwrap(), ["a", "b"]);
        assert_eq!(exactly::<2>("a", 3, "x").unwrap_err().to_string(), "line 3: expected 2 x, found 1");
        assert_eq!(exactly::<2>("a b c d", 3, "x").unwrap_err().to_string(), "line 3: expected 2 x, found 4");
    }
}
