//! The study's Markdown report: sections of text and tables, PNG plots beside it, and every
//! number also in results.json.

use pictures::trade::{Axis, Series, render_trade};
use serde_json::Value;
use std::fmt::Write;

#[derive(Default)]
pub struct Report {
    pub md: String,
    pub plots: Vec<(String, Vec<u8>)>,
    pub data: serde_json::Map<String, Value>,
}

impl Report {
    pub fn heading(&mut self, text: &str) {
        let _ = writeln!(self.md, "\n## {text}\n");
    }

    pub fn para(&mut self, text: &str) {
        let _ = writeln!(self.md, "{text}\n");
    }

    pub fn table(&mut self, header: &[&str], rows: &[Vec<String>]) {
        let _ = writeln!(self.md, "| {} |", header.join(" | "));
        let _ = writeln!(self.md, "|{}|", header.iter().map(|_| "---").collect::<Vec<_>>().join("|"));
        for r in rows {
            let _ = writeln!(self.md, "| {} |", r.join(" | "));
        }
        let _ = writeln!(self.md);
    }

    /// A plot as PNG beside the report, linked from it. A plot with nothing to show is
    /// said so in the text.
    pub fn plot(&mut self, file: &str, title: &str, x: (&str, bool), y: (&str, bool), series: Vec<Series>) {
        let ax = |(label, log): (&str, bool)| Axis { label: label.into(), log };
        match render_trade(title, &ax(x), &ax(y), &series) {
            Ok(png) => {
                let _ = writeln!(self.md, "![{title}]({file})\n");
                self.plots.push((file.into(), png));
            }
            Err(e) => {
                let _ = writeln!(self.md, "(plot {file} not drawn: {e})\n");
            }
        }
    }
}

/// A number with `d` significant digits, or "-" where there is none.
pub fn sig(v: Option<f64>, d: usize) -> String {
    match v {
        Some(x) if x.is_finite() => {
            if x == 0.0 {
                return "0".into();
            }
            // Counts print as integers.
            if x.fract() == 0.0 && x.abs() < 1e7 {
                return format!("{x:.0}");
            }
            let mag = x.abs().log10().floor() as i32;
            if !(-3..6).contains(&mag) {
                return format!("{x:.*e}", d.saturating_sub(1));
            }
            let dec = (d as i32 - 1 - mag).max(0) as usize;
            format!("{x:.dec$}")
        }
        _ => "-".into(),
    }
}

/// A signed percentage with two decimals.
pub fn pct(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite()).map_or("-".into(), |x| format!("{:+.2} %", 100.0 * x))
}

/// Mean and sample standard deviation.
pub fn mean_sd(v: &[f64]) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 { (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
    Some((m, sd))
}

pub fn mean_sd_text(v: &[f64], d: usize) -> String {
    match mean_sd(v) {
        Some((m, sd)) if v.len() > 1 && sd > 0.0 => format!("{} ± {}", sig(Some(m), d), sig(Some(sd), 2)),
        Some((m, _)) => sig(Some(m), d),
        None => "-".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_with_their_significant_digits() {
        assert_eq!(sig(Some(0.012345), 3), "0.0123");
        assert_eq!(sig(Some(1234.5), 3), "1234");
        assert_eq!(sig(Some(9049.0), 3), "9049");
        assert_eq!(sig(Some(2.5e-7), 3), "2.50e-7");
        assert_eq!(sig(None, 3), "-");
        assert_eq!(pct(Some(-0.0123)), "-1.23 %");
        let (m, sd) = mean_sd(&[1.0, 2.0, 3.0]).unwrap();
        assert!((m - 2.0).abs() < 1e-15 && (sd - 1.0).abs() < 1e-15);
    }
}
