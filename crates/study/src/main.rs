//! dvib-study: run the study's sweeps over the stage binaries and write build/study/report.md,
//! its PNG plots and results.json (every number in the report). Runs are cached per variant
//! in <out>/runs/ (see runner.rs), so a rerun after a change redoes only what changed.

use anyhow::{Context, Result};
use clap::Parser;
use std::path::PathBuf;
use study::report::Report;
use study::runner::Runner;
use study::sections::{self, Choice, Plan};

#[derive(Parser)]
#[command(about = "Speed against accuracy: sweeps of the tool's knobs over the real stages, with a Markdown report")]
struct Args {
    /// Output folder (report.md, *.png, results.json, runs/).
    #[arg(short, long, default_value = "build/study")]
    out: PathBuf,
    /// Where the stage binaries are.
    #[arg(long, default_value = "target/release")]
    bins: PathBuf,
    /// The repository root (pipelines/ and its scenario files).
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Worker threads for solve-dynamic (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// The same sweeps on small, short runs (the study's own test).
    #[arg(long)]
    quick: bool,
    /// Run only these sections (comma-separated; default: all). Size fields compare with the
    /// tunnel runs, so `size-fields` needs `tunnel` too.
    #[arg(long, value_delimiter = ',')]
    only: Vec<Section>,
}

/// The report's sections, for `--only`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Section {
    ClosedForms,
    Impact,
    TimeStep,
    Cap,
    InterBlockRule,
    Tunnel,
    SizeFields,
    Unused,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("dvib-study: {e:#}");
        std::process::exit(1);
    }
}

fn run(a: Args) -> Result<()> {
    let plan = if a.quick { Plan::quick() } else { Plan::full() };
    let runner = Runner::new(&a.bins, &a.out.join("runs"), a.threads)?;
    let mut rep = Report::default();
    let mut choices: Vec<Choice> = Vec::new();
    let started = std::time::Instant::now();
    let on = |s: Section| a.only.is_empty() || a.only.contains(&s);
    if on(Section::SizeFields) && !on(Section::Tunnel) {
        anyhow::bail!("--only size-fields needs tunnel too (the size fields are compared with the tunnel runs)");
    }
    if on(Section::ClosedForms) {
        sections::closed_forms(&runner, &plan, &mut rep)?;
    }
    if on(Section::Impact) {
        sections::impact_mesh_and_seeds(&runner, &a.root, &plan, &mut rep, &mut choices)?;
    }
    if on(Section::TimeStep) {
        sections::time_step(&runner, &a.root, &plan, &mut rep, &mut choices)?;
    }
    if on(Section::Cap) {
        sections::compression_cap(&runner, &a.root, &plan, &mut rep)?;
    }
    if on(Section::InterBlockRule) {
        sections::inter_block_rule(&runner, &a.root, &plan, &mut rep)?;
    }
    if on(Section::Tunnel) {
        let tunnel = sections::tunnel_mesh(&runner, &a.root, &plan, &mut rep, &mut choices)?;
        if on(Section::SizeFields) {
            sections::size_fields(&runner, &a.root, &plan, &tunnel, &mut rep)?;
        }
    }
    if on(Section::Unused) {
        sections::unused_features(&runner, &a.root, &plan, &a.bins, &mut rep)?;
    }

    let mut head = Report::default();
    head.para(&format!(
        "# Speed against accuracy ({})\n\nWritten by `dvib-study`{} from the stage binaries in `{}`; every run's files are under \
         `runs/`, every number below is also in `results.json`. Wall times are of one run on this machine (shared and noisy: \
         compare within a table, not across machines). Peak memory is GNU time's maximum resident set of the stage.",
        if a.quick { "quick plan" } else { "make study" },
        if a.quick { " --quick" } else { "" },
        a.bins.display()
    ));
    if !a.only.is_empty() {
        head.para("Only some sections were run (`--only`): the others are not in this report.");
    }
    head.heading("The cheapest settings within 5 % of the finest run");
    let rows: Vec<Vec<String>> = choices
        .iter()
        .map(|c| {
            vec![
                c.scene.clone(),
                c.knob.clone(),
                c.default.clone(),
                c.chosen.clone(),
                if c.same { "yes".into() } else { "no".into() },
                c.why.clone(),
            ]
        })
        .collect();
    head.table(&["scene", "setting", "pipeline default", "cheapest within 5 %", "same", "criterion"], &rows);
    let md = format!("{}{}\nThe study took {:.0} s.\n", head.md, rep.md, started.elapsed().as_secs_f64());
    std::fs::create_dir_all(&a.out)?;
    for (file, png) in &rep.plots {
        std::fs::write(a.out.join(file), png).with_context(|| file.clone())?;
    }
    rep.data.insert("choices".into(), serde_json::json!(choices.iter().map(|c| serde_json::json!({"scene": c.scene, "setting": c.knob, "default": c.default, "chosen": c.chosen, "criterion": c.why})).collect::<Vec<_>>()));
    std::fs::write(a.out.join("results.json"), serde_json::to_string_pretty(&rep.data)?)?;
    std::fs::write(a.out.join("report.md"), md)?;
    eprintln!("dvib-study: wrote {}", a.out.join("report.md").display());
    Ok(())
}
