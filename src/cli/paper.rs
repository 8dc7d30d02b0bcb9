//! `bagnold paper [--out DIR] [--quick]`: the seed paper's experiments in one command.

use std::path::PathBuf;
use std::time::Instant;

use bagnold::io::ResultSet;
use bagnold::paper::{self, Group};

use super::progress::{PlanReporter, ProgressArgs};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output folder (default: out/paper, or out/paper-quick with --quick).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The reduced plan: fewer points, shorter windows, wider error bars (minutes).
    #[arg(long)]
    quick: bool,
    /// Worker threads; points run in parallel (default: all cores).
    #[arg(long, value_parser = super::thread_count)]
    threads: Option<usize>,
    /// Run only these parts (repeatable): table2, table3, figure3, figure4, cell-size;
    /// the points they continue from run too. `loose-rows` (alone) runs the loose rows'
    /// hypotheses instead (issue 13 §3; about 10 min on 2 cores, `--quick` seconds).
    #[arg(long, value_name = "PART")]
    only: Vec<String>,
    /// Redraw the report, CSVs and charts of DIR from its results.json, or a loose-rows folder from its loose-rows.json (no simulation).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["quick", "only", "threads"])]
    replot: Option<PathBuf>,
    #[command(flatten)]
    progress: ProgressArgs,
}

fn part_of(name: &str) -> bagnold::Result<Vec<Group>> {
    Ok(match name {
        "table2" => vec![Group::Table2Loose, Group::Table2Dense],
        "table3" => vec![Group::Table3],
        "figure3" => vec![Group::Figure3],
        "figure4" | "figure5" => vec![Group::Figure4],
        "cell-size" => vec![Group::CellSize],
        other => {
            return Err(bagnold::Error::invalid(
                "--only",
                other,
                "table2, table3, figure3, figure4, figure5, cell-size or loose-rows (alone)",
            ))
        }
    })
}

pub fn run(a: Args) -> bagnold::Result<()> {
    if let Some(dir) = &a.replot {
        // A loose-rows folder holds loose-rows.json instead of results.json.
        let loose = dir.join("loose-rows.json");
        if loose.exists() && !dir.join("results.json").exists() {
            return replot_loose_rows(dir, a.out.as_deref());
        }
        let input = dir.join("results.json");
        let saved = paper::load_results(&input)?;
        let out = a.out.clone().unwrap_or_else(|| dir.clone());
        let outcome = paper::Outcome {
            results: saved.points,
            failures: saved.failures,
        };
        // The input is only read: into another folder it is copied byte for byte.
        let same = std::fs::canonicalize(dir).ok() == std::fs::canonicalize(&out).ok();
        if !same {
            let bytes = std::fs::read(&input)
                .map_err(|e| bagnold::Error::Io(format!("cannot read {}: {e}", input.display())))?;
            bagnold::io::write_atomic(&out.join("results.json"), &bytes)?;
        }
        let set = ResultSet::open(&out)?;
        paper::write_outputs(
            set,
            &outcome,
            saved.quick,
            saved.wall_s,
            saved.threads,
            false,
        )?;
        println!(
            "redrawn from {} -> {}",
            dir.join("results.json").display(),
            out.join("report.md").display()
        );
        return Ok(());
    }
    let threads = match a.threads {
        Some(0) => return Err(bagnold::Error::invalid("--threads", 0, ">= 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if a.only.iter().any(|o| o == "loose-rows") {
        if a.only.len() > 1 {
            return Err(bagnold::Error::invalid(
                "--only",
                a.only.join(","),
                "loose-rows alone (it is a plan of its own)",
            ));
        }
        return loose_rows(a.out, a.quick, threads, a.threads);
    }
    let figure4 = a.only.iter().any(|o| o == "figure4" || o == "figure5");
    let mut keep: Vec<Group> = Vec::new();
    for o in &a.only {
        keep.extend(part_of(o)?);
    }
    let out = a.out.unwrap_or_else(|| {
        PathBuf::from(if a.quick {
            "out/paper-quick"
        } else {
            "out/paper"
        })
    });
    let reporter = PlanReporter::new("paper", &a.progress, true)?;
    // Checked before the plan runs: a bad --out fails now, not after it.
    let results = ResultSet::open(&out)?;
    let mut plan = paper::plan(a.quick);
    if !keep.is_empty() {
        plan = paper::prune(plan, &|p| {
            keep.contains(&p.group) || (figure4 && paper::is_figure4(p))
        });
    }
    let total = paper::count(&plan);
    reporter.set_total(total);
    println!(
        "bagnold paper{}: {total} state points on {threads} threads -> {}",
        if a.quick { " --quick" } else { "" },
        out.display()
    );
    super::warn_threads(a.threads);
    let pool = bagnold::shear::threads::pool(threads, "--threads")?;
    // Points complete in an earlier run into this folder are taken from its checkpoints,
    // points under way continue from theirs.
    let policy = (&bagnold::shear::profile::CheckpointSpec::default()).into();
    let store = paper::Store::in_output(&out, policy);
    store.open()?;
    let (complete, under_way) = store.count();
    if complete + under_way > 0 {
        println!(
            "resuming from {}: {complete} points complete, {under_way} under way",
            store.dir().display()
        );
    }
    let wall = Instant::now();
    let watch = bagnold::shear::checkpoint::watch();
    let outcome = pool.install(|| {
        paper::execute_with(&plan, Some(&store), &|r| reporter.done(r), &|id, p| {
            reporter.progress(id, p)
        })
    });
    drop(watch);
    reporter.finish();
    if bagnold::shear::checkpoint::stop_requested() {
        let (complete, under_way) = store.count();
        return Err(bagnold::Error::Interrupted(format!(
            "{complete} of {total} points complete ({under_way} checkpointed in {}); run the \
             same command again to continue",
            store.dir().display()
        )));
    }
    for f in &outcome.failures {
        eprintln!("point {} failed: {}", f.id, f.message);
    }
    let wall_s = wall.elapsed().as_secs_f64();
    let analysis = paper::write_outputs(results, &outcome, a.quick, wall_s, threads, true)?;
    if let Some(f) = analysis.figure4_fit {
        println!(
            "Figure 4 slope (σn against γ̇, log-log): {:.3} ± {:.3} (95 %, {} points); paper: 2",
            f.slope, f.slope_ci95, f.points
        );
    }
    for (what, _, _, ours, theirs, read) in &analysis.worked {
        println!("Figure 5, {what}: H = {ours:.3} m (paper's law {theirs:.3} m; paper reads about {read} m)");
    }
    println!(
        "wall time {:.1} s ({:.1} min); report: {}",
        wall_s,
        wall_s / 60.0,
        out.join("report.md").display()
    );
    if outcome.failures.is_empty() {
        // The plan ran whole: a later run into this folder starts afresh.
        store.remove()?;
    } else {
        return Err(bagnold::Error::Unstable(format!(
            "{} of {total} points failed (listed in the report): {}",
            outcome.failures.len(),
            outcome
                .failures
                .iter()
                .map(|f| f.id.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok(())
}

/// `bagnold paper --replot DIR` of a loose-rows folder: its report and chart redrawn from
/// `loose-rows.json` (no simulation), into DIR or `--out`.
fn replot_loose_rows(dir: &std::path::Path, out: Option<&std::path::Path>) -> bagnold::Result<()> {
    let input = dir.join("loose-rows.json");
    let saved = paper::loose::load_results(&input)?;
    let out = out.map_or_else(|| dir.to_path_buf(), |o| o.to_path_buf());
    let set = ResultSet::open(&out)?;
    paper::loose::write_outputs(
        set,
        &saved.variants,
        &saved.failures,
        saved.quick,
        saved.wall_s,
        saved.threads,
    )?;
    println!(
        "redrawn from {} -> {}",
        input.display(),
        out.join("report.md").display()
    );
    Ok(())
}

/// `bagnold paper --only loose-rows`: the loose rows' variants, each a fresh packing, in
/// parallel; `report.md`, `loose-rows.json` and the chart into the output folder.
fn loose_rows(
    out: Option<PathBuf>,
    quick: bool,
    threads: usize,
    asked: Option<usize>,
) -> bagnold::Result<()> {
    let out = out.unwrap_or_else(|| {
        PathBuf::from(if quick {
            "out/loose-rows-quick"
        } else {
            "out/loose-rows"
        })
    });
    let results = ResultSet::open(&out)?;
    let variants = paper::loose::plan(quick);
    println!(
        "bagnold paper --only loose-rows{}: {} variants on {threads} threads -> {}",
        if quick { " --quick" } else { "" },
        variants.len(),
        out.display()
    );
    super::warn_threads(asked);
    let pool = bagnold::shear::threads::pool(threads, "--threads")?;
    let wall = Instant::now();
    let (rs, failed) = pool.install(|| paper::loose::execute(&variants));
    let wall_s = wall.elapsed().as_secs_f64();
    for (id, msg) in &failed {
        eprintln!("variant {id} failed: {msg}");
    }
    paper::loose::write_outputs(results, &rs, &failed, quick, wall_s, threads)?;
    for line in paper::loose::findings(&rs) {
        println!("- {line}");
    }
    println!(
        "wall time {:.1} s ({:.1} min); report: {}",
        wall_s,
        wall_s / 60.0,
        out.join("report.md").display()
    );
    if failed.is_empty() {
        Ok(())
    } else {
        Err(bagnold::Error::Unstable(format!(
            "{} of {} variants failed (listed in the report)",
            failed.len(),
            variants.len()
        )))
    }
}
