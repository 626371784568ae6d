//! Running the real stage binaries on a scenario variant, as a user's make pipeline does, and
//! keeping what each stage cost (wall time; peak memory where /usr/bin/time is there).
//!
//! A run's directory holds the scenario it ran (a typed [`Scenario`], validated, written with
//! serde as the stages read it) and `run.json`; a run whose scenario, stages and stage binaries
//! (their modification times) are unchanged is read back instead of rerun, so `make study`
//! after an edit of one sweep reruns only that sweep.

use anyhow::{Context, Result};
use scenario::Scenario;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Which stages past the geometry chain (voronoi-gen, dvib-mesh, classify-bonds) a run does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stages {
    pub statics: bool,
    pub dynamic: bool,
    pub report: bool,
}

impl Stages {
    pub const GEOMETRY: Stages = Stages { statics: false, dynamic: false, report: false };
    pub const STATIC: Stages = Stages { statics: true, dynamic: false, report: false };
    pub const DYNAMIC: Stages = Stages { statics: false, dynamic: true, report: false };
    pub const IMPACT: Stages = Stages { statics: false, dynamic: true, report: true };
    pub const TUNNEL: Stages = Stages { statics: true, dynamic: true, report: true };
}

/// One finished (or failed) run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Run {
    pub name: String,
    pub dir: PathBuf,
    /// What decides whether the run is up to date: the scenario (as written), stages,
    /// binaries' stamps.
    pub key: Value,
    /// Wall time per stage (s), in the order run.
    pub seconds: BTreeMap<String, f64>,
    /// Peak resident memory per stage (MB), where measured.
    pub peak_mb: BTreeMap<String, f64>,
    /// The first stage that failed and its message.
    pub failed: Option<String>,
}

impl Run {
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// A JSON file the stages wrote (model.json, static.json, dynamic.json, report.json).
    pub fn json(&self, name: &str) -> Result<Value> {
        let p = self.file(name);
        let text = std::fs::read_to_string(&p).with_context(|| format!("{}", p.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}", p.display()))
    }

    /// The scenario the run ran (scenario.json), parsed.
    pub fn scenario(&self) -> Result<Scenario> {
        let p = self.file("scenario.json");
        let text = std::fs::read_to_string(&p).with_context(|| format!("{}", p.display()))?;
        scenario::parse(&text).with_context(|| format!("{}", p.display()))
    }

    /// An MSH file the stages wrote.
    pub fn msh(&self, name: &str) -> Result<msh::Mesh> {
        let p = self.file(name);
        let f = std::fs::File::open(&p).with_context(|| format!("{}", p.display()))?;
        msh::read_from(std::io::BufReader::new(f)).with_context(|| format!("{}", p.display()))
    }

    pub fn model(&self, thickness: f64) -> Result<dvib::Model> {
        let m = self.msh("model.msh")?;
        chain_files::from_msh(&m, thickness).map_err(|e| anyhow::anyhow!("model.msh: {e}"))
    }

    /// Total wall time of the named stages (s).
    pub fn cost(&self, stages: &[&str]) -> f64 {
        stages.iter().filter_map(|s| self.seconds.get(*s)).sum()
    }

    /// Wall time of every stage (s).
    pub fn total_seconds(&self) -> f64 {
        self.seconds.values().sum()
    }

    /// Largest peak memory of any stage (MB).
    pub fn peak(&self) -> Option<f64> {
        self.peak_mb.values().copied().reduce(f64::max)
    }

    pub fn ok(&self) -> bool {
        self.failed.is_none()
    }

    /// Bonds in the model (model.json).
    pub fn bonds(&self) -> Option<f64> {
        self.json("model.json").ok()?["bonds"]["total"].as_f64()
    }
}

pub struct Runner {
    bins: PathBuf,
    root: PathBuf,
    threads: Option<usize>,
    stamps: Value,
    pub verbose: bool,
}

const STAGES: [&str; 6] =
    ["voronoi-gen", "dvib-mesh", "classify-bonds", "solve-static", "solve-dynamic", "fragment-report"];

impl Runner {
    /// `bins`: where the stage binaries are; `root`: where the runs go (one folder each).
    pub fn new(bins: &Path, root: &Path, threads: Option<usize>) -> Result<Runner> {
        let mut stamps = serde_json::Map::new();
        for s in STAGES {
            let p = bins.join(s);
            let meta =
                std::fs::metadata(&p).with_context(|| format!("stage binary {} (run `make` first)", p.display()))?;
            let t = meta.modified()?.duration_since(std::time::UNIX_EPOCH)?.as_nanos();
            stamps.insert(s.into(), Value::String(format!("{t}:{}", meta.len())));
        }
        std::fs::create_dir_all(root)?;
        Ok(Runner {
            bins: bins.to_path_buf(),
            root: root.to_path_buf(),
            threads,
            stamps: Value::Object(stamps),
            verbose: true,
        })
    }

    /// Run the chain on `scenario` in `<root>/<name>/`, or read back an up-to-date run. A
    /// scenario that does not validate is a failed run (its first stage would refuse it).
    pub fn run(&self, name: &str, scenario: &Scenario, stages: Stages) -> Result<Run> {
        let dir = self.root.join(name);
        // The key holds the scenario as written: the file's text, parsed back.
        let text = serde_json::to_string_pretty(scenario)?;
        let written: Value = serde_json::from_str(&text)?;
        let key = serde_json::json!({ "scenario": written, "stages": stages, "binaries": self.stamps, "threads": self.threads });
        let record = dir.join("run.json");
        if let Ok(text) = std::fs::read_to_string(&record)
            && let Ok(old) = serde_json::from_str::<Run>(&text)
            && old.key == key
        {
            return Ok(old);
        }
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir)?;
        let scen = dir.join("scenario.json");
        std::fs::write(&scen, text)?;
        let mut run = Run {
            name: name.into(),
            dir: dir.clone(),
            key,
            seconds: BTreeMap::new(),
            peak_mb: BTreeMap::new(),
            failed: None,
        };
        if let Err(e) = scenario::validate(scenario) {
            if self.verbose {
                eprintln!("study: {name}: the scenario is invalid: {e}");
            }
            run.failed = Some(format!("scenario: {e}"));
            std::fs::write(&record, serde_json::to_string_pretty(&run)?)?;
            return Ok(run);
        }
        if self.verbose {
            eprintln!("study: running {name}");
        }
        let f = |n: &str| dir.join(n).into_os_string();
        let s = scen.clone().into_os_string();
        let o: OsString = "-o".into();
        let mut plan: Vec<(&str, Vec<OsString>)> = vec![
            ("voronoi-gen", vec![s.clone(), o.clone(), f("blocks.json")]),
            ("dvib-mesh", vec![s.clone(), o.clone(), f("mesh.msh")]),
            ("classify-bonds", vec![s.clone(), f("mesh.msh"), f("blocks.json"), o.clone(), f("model.msh")]),
        ];
        if stages.statics {
            plan.push(("solve-static", vec![s.clone(), f("model.msh"), o.clone(), f("static.msh")]));
        }
        if stages.dynamic {
            let mut a = vec![s.clone(), f("model.msh")];
            if stages.statics {
                a.extend(["--initial".into(), f("static.msh")]);
            }
            a.extend([o.clone(), f("dynamic.msh")]);
            if let Some(t) = self.threads {
                a.extend(["--threads".into(), t.to_string().into()]);
            }
            plan.push(("solve-dynamic", a));
        }
        if stages.report {
            plan.push((
                "fragment-report",
                vec![s.clone(), f("model.msh"), f("dynamic.msh"), f("blocks.json"), o.clone(), f("report.json")],
            ));
        }
        for (stage, args) in plan {
            match self.stage(&dir, stage, &args) {
                Ok((secs, peak)) => {
                    run.seconds.insert(stage.into(), secs);
                    if let Some(p) = peak {
                        run.peak_mb.insert(stage.into(), p);
                    }
                }
                Err(msg) => {
                    if self.verbose {
                        eprintln!("study: {name}: {msg}");
                    }
                    run.failed = Some(msg);
                    break;
                }
            }
        }
        std::fs::write(&record, serde_json::to_string_pretty(&run)?)?;
        Ok(run)
    }

    fn stage(&self, dir: &Path, stage: &str, args: &[OsString]) -> std::result::Result<(f64, Option<f64>), String> {
        let exe = self.bins.join(stage);
        let rss = dir.join(format!("{stage}.peak-kb"));
        let timer = Path::new("/usr/bin/time");
        let mut cmd = if timer.exists() {
            let mut c = Command::new(timer);
            c.arg("-f").arg("%M").arg("-o").arg(&rss).arg(&exe);
            c
        } else {
            Command::new(&exe)
        };
        cmd.args(args).arg("--quiet");
        let t0 = Instant::now();
        let out = cmd.output().map_err(|e| format!("{stage}: cannot run {}: {e}", exe.display()))?;
        let secs = t0.elapsed().as_secs_f64();
        if !out.status.success() {
            let err = String::from_utf8_lossy(&out.stderr);
            let line = err
                .lines()
                .rev()
                .find(|l| !l.trim().is_empty() && !l.starts_with("Command exited"))
                .unwrap_or("")
                .trim();
            return Err(format!(
                "{stage} exited with {}: {line}",
                out.status.code().map_or("a signal".into(), |c| c.to_string())
            ));
        }
        // GNU time writes the peak resident set in kB as the file's last line.
        let peak = std::fs::read_to_string(&rss)
            .ok()
            .and_then(|t| t.lines().last()?.trim().parse::<f64>().ok())
            .map(|kb| kb / 1024.0);
        Ok((secs, peak))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_invalid_scenario_is_a_failed_run_that_runs_no_stage() {
        let dir = std::env::temp_dir().join(format!("study-runner-test-{}", std::process::id()));
        let bins = dir.join("bins");
        std::fs::create_dir_all(&bins).unwrap();
        // Stand-ins for the stage binaries: the runner only stamps them unless a stage runs.
        for s in STAGES {
            std::fs::write(bins.join(s), "").unwrap();
        }
        let mut runner = Runner::new(&bins, &dir.join("runs"), None).unwrap();
        runner.verbose = false;
        let run = runner.run("bad", &crate::scenes::patch(-1.0), Stages::STATIC).unwrap();
        let failed = run.failed.clone().unwrap();
        assert!(failed.starts_with("scenario: ") && failed.contains("mesh_size"), "{failed}");
        assert!(run.seconds.is_empty());
        // The scenario is written as it was given, and the failure is kept like any run's.
        let text = std::fs::read_to_string(run.file("scenario.json")).unwrap();
        assert!(text.contains("\"mesh_size\": -1.0"), "{text}");
        let again = runner.run("bad", &crate::scenes::patch(-1.0), Stages::STATIC).unwrap();
        assert_eq!((again.key, again.failed), (run.key, run.failed));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
