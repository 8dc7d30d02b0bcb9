//! `bagnold sweep PROFILE`: list a profile's sweep, run one point of it (for a Slurm array
//! task or a GNU parallel job), or run every point on this machine.

use std::path::{Path, PathBuf};

use bagnold::error::Error;
use bagnold::shear::checkpoint;
use bagnold::shear::run::Summary;
use bagnold::shear::sweep::folder::{point_dir, run_all, run_point, Outcome, Plan};
use bagnold::shear::sweep::{self, Point};

use super::progress::{PlanReporter, ProgressArgs, Reporter};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A profile with a [sweep] table, e.g. profiles/sweeps/figure4.toml.
    profile: PathBuf,
    /// Print the points, one a line (K, then its key=value overrides), and their count.
    #[arg(long, conflicts_with_all = ["count", "point", "out", "jobs", "threads"])]
    list: bool,
    /// Print only the number of points (e.g. to size a job array).
    #[arg(long, conflicts_with_all = ["point", "out", "jobs", "threads"])]
    count: bool,
    /// Run only point K (from 0, as --list numbers them) into DIR/point-K.
    #[arg(long, value_name = "K", conflicts_with = "jobs")]
    point: Option<usize>,
    /// The sweep's folder (default: out/<profile name>): sweep-plan.json and point-K/.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Points run at once, each on one thread, when running them all (default: every
    /// core).
    #[arg(long, value_name = "N", value_parser = super::job_count)]
    jobs: Option<usize>,
    /// Threads of a --point run (default as `bagnold run`: 1 below 25 000 particles).
    #[arg(long, requires = "point", value_parser = super::thread_count)]
    threads: Option<usize>,
    #[command(flatten)]
    progress: ProgressArgs,
}

pub fn run(a: Args) -> bagnold::Result<()> {
    let sweep = sweep::load(&a.profile)?;
    let n = sweep.points.len();
    if a.count {
        println!("{n}");
        return Ok(());
    }
    if a.list {
        for p in &sweep.points {
            println!("{} {}", p.index, p.label());
        }
        println!("{n} point{}", if n == 1 { "" } else { "s" });
        return Ok(());
    }
    if let Some(k) = a.point.filter(|&k| k >= n) {
        return Err(Error::invalid(
            "--point",
            k,
            &format!(
                "a point of this sweep: 0 to {} ({n} points; `bagnold sweep {} --list`)",
                n - 1,
                a.profile.display()
            ),
        ));
    }
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| default_out(&sweep, &a.profile));
    let plan = Plan::of(&sweep, &a.profile);
    plan.settle(&dir)?;
    match a.point {
        Some(k) => one(&a, &plan, &sweep, k, &dir),
        None => all(&a, &plan, &sweep, &dir),
    }
}

/// `out/<the profile's name, or the file's stem>`, as `bagnold run` names its folder.
fn default_out(sweep: &sweep::Sweep, profile: &Path) -> PathBuf {
    let name = sweep.points[0].profile.name.clone().unwrap_or_else(|| {
        profile
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "sweep".into())
    });
    PathBuf::from("out").join(bagnold::shear::profile::folder_name(&name))
}

/// One line for a point that ran.
fn report(p: &Point, s: &Summary, dir: &Path) -> String {
    format!(
        "point {} ({}): e = {:.4} ± {:.4}, γ̇d = {:.4} m/s, I = {:.3}, μ = {:.3}, σn = {:.1} Pa, \
         {} at strain {:.1}, {:.1} s -> {}",
        p.index,
        p.label(),
        s.void_ratio,
        s.void_ratio_stderr,
        s.gamma_dot_d_m_per_s,
        s.inertial_number,
        s.stress_ratio,
        s.sigma_n_pa,
        s.stop_reason,
        s.strain,
        s.wall_s,
        point_dir(dir, p.index).display()
    )
}

fn one(a: &Args, plan: &Plan, sweep: &sweep::Sweep, k: usize, dir: &Path) -> bagnold::Result<()> {
    super::warn_threads(a.threads);
    let p = &sweep.points[k];
    let label = p.label();
    let reporter = Reporter::new(
        &format!("sweep point {k}"),
        &a.progress,
        p.profile.output.progress,
    )?;
    super::at(format!("sweep point {k} ({label}): strain 0"));
    let watch = checkpoint::watch();
    let outcome = run_point(plan, sweep, k, dir, a.threads, &mut &reporter);
    drop(watch);
    reporter.finish();
    let here = point_dir(dir, k);
    match outcome {
        Ok(Outcome::Ran(s)) => println!("{}", report(p, &s, dir)),
        Ok(Outcome::Complete) => println!(
            "point {k} ({label}): already finished in {}",
            here.display()
        ),
        Ok(Outcome::Interrupted { strain }) => {
            return Err(Error::Interrupted(format!(
                "sweep point {k} ({label}): strain {strain:.2}; checkpoint {}, the partial \
                 summary written, no manifest.json (incomplete); run the same command again \
                 to continue",
                here.join(checkpoint::FILE).display()
            )))
        }
        Ok(Outcome::NotStarted) => {
            return Err(Error::Interrupted(format!(
                "sweep point {k} ({label}): before it started"
            )))
        }
        Err(e) => {
            eprintln!(
                "bagnold: sweep point {k} ({label}) failed; its error is in {}",
                here.join("error.json").display()
            );
            return Err(e);
        }
    }
    Ok(())
}

fn all(a: &Args, plan: &Plan, sweep: &sweep::Sweep, dir: &Path) -> bagnold::Result<()> {
    let n = sweep.points.len();
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let jobs = a.jobs.unwrap_or(cores);
    if jobs > cores {
        eprintln!("bagnold: warning: --jobs {jobs} on {cores} cores; more points at once than cores only share them");
    }
    let reporter = PlanReporter::new(
        "sweep",
        &a.progress,
        sweep.points[0].profile.output.progress,
    )?;
    reporter.set_total(n);
    super::at(format!("sweep {}: 0 of {n} points ended", dir.display()));
    let watch = checkpoint::watch();
    let outcomes = run_all(
        plan,
        sweep,
        dir,
        jobs,
        |p, progress| reporter.progress(&format!("point {}", p.index), progress),
        |p, r| {
            let id = format!("point {}", p.index);
            let ran = !matches!(r, Ok(Outcome::Complete));
            let (mut ended, mut failure) = (0, None);
            reporter.ended(&id, ran, |done| {
                ended = done;
                match r {
                    Ok(Outcome::Ran(s)) => Some(format!("[{done}/{n}] {}", report(p, s, dir))),
                    Ok(Outcome::Complete) => Some(format!(
                        "[{done}/{n}] point {} ({}): already finished",
                        p.index,
                        p.label()
                    )),
                    Ok(Outcome::Interrupted { strain }) => Some(format!(
                    "[{done}/{n}] point {} ({}): interrupted at strain {strain:.2}, checkpoint \
                     written",
                    p.index,
                    p.label()
                )),
                    Ok(Outcome::NotStarted) => None,
                    // On stderr, after the count (the reporter's lock is held here).
                    Err(e) => {
                        failure = Some(format!(
                            "[{done}/{n}] point {} ({}) failed: {e}",
                            p.index,
                            p.label()
                        ));
                        None
                    }
                }
            });
            if let Some(line) = failure {
                reporter.eprintln(&line);
            }
            super::at(format!(
                "sweep {}: {ended} of {n} points ended",
                dir.display()
            ));
        },
    );
    drop(watch);
    reporter.finish();
    let count =
        |f: fn(&Outcome) -> bool| outcomes.iter().filter(|r| r.as_ref().is_ok_and(f)).count();
    let ran = count(|o| matches!(o, Outcome::Ran(_)));
    let complete = ran + count(|o| matches!(o, Outcome::Complete));
    let failed: Vec<usize> = (0..n).filter(|&k| outcomes[k].is_err()).collect();
    let failures = if failed.is_empty() {
        String::new()
    } else {
        format!(
            ", {} failed (point {}; each folder's error.json holds its error)",
            failed.len(),
            failed
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    if checkpoint::stop_requested() {
        let stopped: Vec<String> = outcomes
            .iter()
            .enumerate()
            .filter(|(_, r)| matches!(r, Ok(Outcome::Interrupted { .. })))
            .map(|(k, _)| k.to_string())
            .collect();
        return Err(Error::Interrupted(format!(
            "sweep {}: {complete} of {n} points finished{failures}, {} checkpointed (point {}); \
             run the same command again to continue",
            dir.display(),
            stopped.len(),
            if stopped.is_empty() {
                "–".to_string()
            } else {
                stopped.join(", ")
            }
        )));
    }
    println!(
        "sweep {}: {complete} of {n} points finished ({ran} run now, {} before){failures}; merge \
         them with `bagnold collect {}`",
        dir.display(),
        complete - ran,
        dir.display()
    );
    // The exit code is the first failed point's.
    match outcomes.into_iter().find_map(Result::err) {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
