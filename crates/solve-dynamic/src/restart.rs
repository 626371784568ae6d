//! The restart file (docs/files.md, dynamic.restart.json): written beside dynamic.msh at the
//! end of every complete run, it holds the solver's whole state at the last frame (the frame's
//! own fields are rounded to what a reader needs: displacements, not positions; no bond
//! history values, no contact state), the scenario of the run, and what the summary reports
//! of the run's start. `--restart dynamic.msh` reads both and goes on from there.

use std::path::Path;

use chain_files::StateFrame;
use explicit::RestartState;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use stage::StageError;

/// The format's version; a file of another is refused.
pub const VERSION: u32 = 1;

/// The key a restart may change.
pub const FREE_KEY: &str = "dynamic.duration";

/// dynamic.restart.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestartFile {
    pub version: u32,
    /// A fingerprint of the model file the run read ([`fingerprint`]).
    pub model: String,
    /// The scenario of the run (as the stages read it, defaults filled in).
    pub scenario: Value,
    /// Whether the run started from a static state (so after the scenario's excavation, with
    /// quiet sides by default).
    pub from_static: bool,
    /// The last frame of dynamic.msh: its index and time (s), which the state is of.
    pub frame: i64,
    pub time: f64,
    /// The time step and stable bound at the start of the first run (s), as dynamic.json
    /// reports them; the first also places the history records.
    pub dt_start: f64,
    pub dt_stable_start: Option<f64>,
    /// The energy balance error's terms over the records so far (`frames::balance_terms`).
    pub balance: [f64; 3],
    pub state: RestartState,
}

/// The restart file beside a state file: `dir/dynamic.msh` gives `dir/dynamic.restart.json`.
pub fn path_beside(state: &Path) -> std::path::PathBuf {
    stage::beside(state, "restart.json")
}

/// A fingerprint of a file's bytes (64-bit FNV-1a, hex): a restart of another model is
/// refused even where its mesh is the same (other blocks, other bond kinds).
pub fn fingerprint(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(FNV_START, bytes))
}

/// [`fingerprint`] of what `reader` holds, read a buffer at a time (the file is not held
/// beside the mesh read from it).
pub fn fingerprint_of(mut reader: impl std::io::Read) -> std::io::Result<String> {
    let (mut h, mut buf) = (FNV_START, vec![0u8; 1 << 16]);
    loop {
        match reader.read(&mut buf)? {
            0 => return Ok(format!("{h:016x}")),
            n => h = fnv1a(h, &buf[..n]),
        }
    }
}

/// A file's [`fingerprint_of`], computed on a thread of its own from [`Fingerprint::start`]
/// (beside the reading and setup of a stage, which use one core: at 1e6 bonds the hash of the
/// model file is a fifth of a second), and waited for when first needed.
pub struct Fingerprint {
    path: std::path::PathBuf,
    thread: Option<std::thread::JoinHandle<std::io::Result<String>>>,
    value: String,
}

impl Fingerprint {
    pub fn start(path: &Path) -> Self {
        let file = path.to_path_buf();
        let thread = std::thread::spawn(move || std::fs::File::open(file).and_then(fingerprint_of));
        Fingerprint { path: path.to_path_buf(), thread: Some(thread), value: String::new() }
    }

    /// The fingerprint; an error names the file it could not read (exit status 2).
    pub fn wait(&mut self) -> Result<&str, StageError> {
        if let Some(thread) = self.thread.take() {
            let read = thread.join().map_err(|_| StageError::run("the model file's fingerprint panicked"))?;
            self.value = read.map_err(|e| StageError::input(&self.path, format!("cannot read: {e}")))?;
        }
        Ok(&self.value)
    }
}

const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;

fn fnv1a(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// Reads a restart file; errors name the file (exit status 2).
pub fn read(path: &Path) -> Result<RestartFile, StageError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        StageError::input(
            path,
            format!("cannot read the restart file ({e}); a complete run writes it beside its dynamic.msh"),
        )
    })?;
    let file: RestartFile = serde_json::from_str(&text).map_err(|e| StageError::input(path, e))?;
    if file.version != VERSION {
        return Err(StageError::input(path, format!("version: {}, this stage reads {VERSION}", file.version)));
    }
    Ok(file)
}

/// Writes a restart file atomically (compact: it holds a few numbers per node and bond).
pub fn write(path: &Path, file: &RestartFile) -> Result<(), StageError> {
    // Streamed to the file: gathered in memory first, it would be the stage's peak.
    stage::write_atomic(path, |w| serde_json::to_writer(w, file).map_err(std::io::Error::other))
}

/// The first key (a dotted path, `[i]` for array entries) where two scenarios differ, other
/// than [`FREE_KEY`], with both values.
pub fn differing_key(was: &Value, now: &Value) -> Option<(String, String, String)> {
    fn walk(path: &str, a: &Value, b: &Value) -> Option<(String, String, String)> {
        if path == FREE_KEY {
            return None;
        }
        let join = |k: &str| if path.is_empty() { k.to_string() } else { format!("{path}.{k}") };
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                keys.into_iter()
                    .find_map(|k| walk(&join(k), x.get(k).unwrap_or(&Value::Null), y.get(k).unwrap_or(&Value::Null)))
            }
            (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
                x.iter().zip(y).enumerate().find_map(|(i, (p, q))| walk(&format!("{path}[{i}]"), p, q))
            }
            _ if a == b => None,
            _ => Some((path.to_string(), a.to_string(), b.to_string())),
        }
    }
    walk("", was, now)
}

/// Refuses a restart file of a run on another model file than `model` (its fingerprint).
pub fn check_model(file: &RestartFile, fingerprint: &str, restart: &Path, model: &Path) -> Result<(), StageError> {
    if file.model == fingerprint {
        return Ok(());
    }
    Err(StageError::input(
        restart,
        format!("its run read another model than {}: not a state of this model", model.display()),
    ))
}

/// Refuses a continuation that an uninterrupted run could not match: a scenario that differs
/// from the restarted run's in another key than [`FREE_KEY`], a duration not past the restart
/// time, a restart frame that is not on the scenario's frame grid (its index and time).
pub fn check_continuation(
    file: &RestartFile,
    scenario: &Value,
    dynamic: &scenario::Dynamic,
    scenario_path: &Path,
    restart: &Path,
) -> Result<(), StageError> {
    if let Some((key, was, now)) = differing_key(&file.scenario, scenario) {
        return Err(StageError::input(
            scenario_path,
            format!("{key}: {now} here, {was} in the run being restarted; a restart may change {FREE_KEY} only"),
        ));
    }
    let (k, t, dt) = (file.frame, file.time, file.state.dt);
    if dynamic.duration <= t + 0.5 * dt {
        return Err(StageError::input(
            scenario_path,
            format!("dynamic.duration: {} s is not past the restart time {t} s", dynamic.duration),
        ));
    }
    let times = crate::frames::frame_times(dynamic.duration, dynamic.output_interval);
    if usize::try_from(k).map_or(true, |k| times.get(k).is_none_or(|&at| (at - t).abs() > 0.5 * dt)) {
        return Err(StageError::input(
            restart,
            format!(
                "its last frame ({k}, at {t} s) is not frame {k} of the scenario's frames, k * \
                 dynamic.output_interval: an uninterrupted run would not stand there (restart from a run \
                 whose duration is a multiple of dynamic.output_interval)"
            ),
        ));
    }
    Ok(())
}

/// Checks that the state file's last frame is the one the restart file is of: the same index
/// and time, and displacements equal to the state's positions less the reference positions.
pub fn check_frame(file: &RestartFile, frame: &StateFrame, reference: &[math::Point]) -> Result<(), String> {
    if frame.index != file.frame || frame.time.to_bits() != file.time.to_bits() {
        return Err(format!(
            "its last frame is frame {} at {} s, but its restart file is of frame {} at {} s",
            frame.index, frame.time, file.frame, file.time
        ));
    }
    let p = &file.state.positions;
    if p.len() != frame.displacement.len() || reference.len() != p.len() {
        return Err(format!("its restart file holds {} nodes, the frame {}", p.len(), frame.displacement.len()));
    }
    for (i, ((p, u), x0)) in p.iter().zip(&frame.displacement).zip(reference).enumerate() {
        let d = [p[0] - x0.x, p[1] - x0.y];
        if d[0].to_bits() != u.x.to_bits() || d[1].to_bits() != u.y.to_bits() {
            return Err(format!("node {i}: its displacement differs from its restart file's position"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_fingerprint_of_a_reader_is_that_of_its_bytes() {
        let bytes: Vec<u8> = (0..200_000u32).map(|i| (i * 7919 % 251) as u8).collect();
        assert_eq!(fingerprint_of(&bytes[..]).unwrap(), fingerprint(&bytes));
        // FNV-1a's published value for the empty input.
        assert_eq!(fingerprint(b""), "cbf29ce484222325");
    }

    #[test]
    fn the_first_differing_key_is_named_and_the_duration_is_free() {
        let a = json!({"dynamic": {"duration": 1.0, "dt": "auto"}, "bodies": [{"E": 1.0}, {"E": 2.0}]});
        let b = json!({"dynamic": {"duration": 2.0, "dt": "auto"}, "bodies": [{"E": 1.0}, {"E": 2.0}]});
        assert_eq!(differing_key(&a, &b), None);
        let c = json!({"dynamic": {"duration": 2.0, "dt": 1e-6}, "bodies": [{"E": 1.0}, {"E": 3.0}]});
        assert_eq!(differing_key(&a, &c).unwrap().0, "bodies[1].E");
        let d = json!({"dynamic": {"duration": 2.0, "dt": "auto", "output_interval": 0.1}, "bodies": a["bodies"]});
        assert_eq!(differing_key(&a, &d).unwrap().0, "dynamic.output_interval");
    }

    #[test]
    fn floats_survive_the_file_bit_for_bit() {
        let xs = [0.1, -0.0, 5e-324, 1.0 / 3.0, -2.5e-300, f64::MAX, 123456.789e10];
        let text = serde_json::to_string(&xs).unwrap();
        let back: Vec<f64> = serde_json::from_str(&text).unwrap();
        for (a, b) in xs.iter().zip(&back) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a} came back as {b}");
        }
    }
}
