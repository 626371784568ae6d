//! Mutation fuzzing of the two readers every stage trusts with user files: the scenario
//! parser and the MSH reader (with model-io on top). 1e5 mutated inputs each, from a fixed
//! seed (reproducible); every one must give Ok or Err, never a panic. (Issue 6 asks for
//! this; a coverage-guided cargo-fuzz harness would go further.)

use chain_tests::root;
use std::panic;

/// xorshift64*: a small, portable generator for reproducible mutations.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Tokens that a mutation splices in: the interesting values of both formats.
const TOKENS: &[&str] = &[
    "-1", "0", "1e309", "-0.0", "NaN", "null", "true", "\"\"", "[]", "{}", "1e-320", "18446744073709551616",
    "\n", " ", "$EndNodes", "$Nodes", "$Elements", "$EndElements", "$NodeData", "\"", ",", ":", "99999999",
];

fn mutate(rng: &mut Rng, src: &[u8]) -> Vec<u8> {
    let mut v = src.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(v.len() + 1);
        match rng.below(6) {
            0 if !v.is_empty() => {
                let i = at.min(v.len() - 1);
                v[i] ^= 1 << rng.below(8);
            }
            1 => {
                let end = (at + rng.below(64)).min(v.len());
                v.drain(at..end);
            }
            2 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                v.splice(at..at, t.bytes());
            }
            3 => v.truncate(at),
            4 if !v.is_empty() => {
                // Duplicate a slice: repeated keys, lines, sections.
                let end = (at + rng.below(200)).min(v.len());
                let piece: Vec<u8> = v[at.min(end)..end].to_vec();
                v.splice(at..at, piece);
            }
            _ => {
                let i = rng.below(v.len().max(1));
                if i < v.len() && v[i].is_ascii_digit() {
                    v[i] = b'0' + rng.below(10) as u8;
                }
            }
        }
    }
    v
}

fn fuzz(name: &str, seed: u64, src: &[u8], cases: usize, f: impl Fn(&str) + panic::RefUnwindSafe) {
    let mut rng = Rng(seed);
    let hook = panic::take_hook();
    panic::set_hook(Box::new(|_| {}));
    let mut failures = Vec::new();
    for k in 0..cases {
        let input = mutate(&mut rng, src);
        let text = String::from_utf8_lossy(&input);
        if panic::catch_unwind(|| f(&text)).is_err() {
            failures.push(k);
            if failures.len() >= 5 {
                break;
            }
        }
    }
    panic::set_hook(hook);
    assert!(failures.is_empty(), "{name}: cases {failures:?} of seed {seed} panicked");
}

#[test]
fn the_scenario_reader_never_panics() {
    let src = std::fs::read(root().join("pipelines/tunnel/tunnel.json")).unwrap();
    fuzz("scenario", 0x5eed_0001, &src, 100_000, |t| {
        let _ = scenario::parse(t);
    });
    let src = std::fs::read(root().join("pipelines/impact/impact.json")).unwrap();
    fuzz("scenario", 0x5eed_0002, &src, 20_000, |t| {
        let _ = scenario::parse(t);
    });
}

#[test]
fn the_msh_and_model_readers_never_panic() {
    let src = std::fs::read(root().join("data/golden/small/mesh.msh")).unwrap();
    fuzz("mesh.msh", 0x5eed_0003, &src, 100_000, |t| {
        if let Ok(m) = msh::read(t) {
            let _ = m.validate();
        }
    });
    let src = std::fs::read(root().join("data/golden/small/model.msh")).unwrap();
    fuzz("model.msh", 0x5eed_0004, &src, 20_000, |t| {
        if let Ok(m) = msh::read(t) {
            let _ = model_io::from_msh(&m, 1.0);
        }
    });
}
