//! Snapshots ParaView opens: what `[output] snapshots_every_*` writes is read back with a
//! real XML parser (roxmltree) and checked against the run's own state.
//!
//! Contract:
//! - every `.vtp` is well-formed VTK XML PolyData whose arrays decode (base64, a UInt64
//!   byte count, then little-endian values) to exactly the particle store's columns at
//!   that step, in id order: positions (x, y wrapped as `Domain::wrap_coord` wraps them),
//!   id, kind (the cell's group), radius, velocity, angular velocity, force, and the box
//!   as field data; bit for bit, as the format stores the f64 bits (no tolerance);
//! - `snapshots.pvd` lists one data set per file, in order, at the cell's simulated
//!   times, strictly increasing; every file it names exists and the result set's
//!   manifest lists it;
//! - observing changes nothing: the run's summary and samples are bitwise those of the
//!   same run without snapshots;
//! - a strain interval writes the start, the first step past each interval and the end;
//! - `bagnold run` and `bagnold target` put the series in their result sets' manifests;
//! - the profile keys are validated by name.
//!
//! A 300-particle cell for 0.35 strain, five times (under 2 s).

use std::collections::HashMap;
use std::path::Path;

use bagnold::io::ResultSet;
use bagnold::scene::shear_cell::ShearCell;
use bagnold::shear::observe::RunObserver;
use bagnold::shear::profile::{self, Profile};
use bagnold::shear::run::{run_observed, run_to_steady, timeseries_csv};
use bagnold::shear::snapshot::{Every, Snapshots, COLLECTION};
use base64::Engine;

const EVERY_STEPS: u64 = 2000;

fn small() -> Profile {
    let text = std::fs::read_to_string("profiles/seed-dense.toml").unwrap();
    let sets: Vec<String> = [
        "cell.particles=300",
        "cell.lx_d=6",
        "cell.ly_d=6",
        "measure.min_strain=0.1",
        "measure.max_strain=0.35",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    profile::parse(&text, &sets).unwrap()
}

/// The state a snapshot must hold, by id.
#[derive(Debug)]
struct State {
    time_s: f64,
    strain: f64,
    points: Vec<f64>,
    id: Vec<u32>,
    kind: Vec<u8>,
    radius: Vec<f64>,
    vel: Vec<f64>,
    omega: Vec<f64>,
    force: Vec<f64>,
    lengths: [f64; 3],
    bottom_z: f64,
    lid_z: f64,
}

fn state(cell: &ShearCell) -> State {
    let (h, c) = (cell.sim().particles().hot(), cell.sim().particles().cold());
    let n = c.id.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| c.id[i]);
    let dom = cell.sim().domain();
    let v3 = |col: &bagnold::engine::store::Vec3Cols| -> Vec<f64> {
        order.iter().flat_map(|&i| col.get(i)).collect()
    };
    State {
        time_s: cell.sim().time(),
        strain: cell.strain(),
        points: order
            .iter()
            .flat_map(|&i| {
                let p = h.pos.get(i);
                [dom.wrap_coord(0, p[0]), dom.wrap_coord(1, p[1]), p[2]]
            })
            .collect(),
        id: order.iter().map(|&i| c.id[i]).collect(),
        kind: order.iter().map(|&i| c.group[i] as u8).collect(),
        radius: order.iter().map(|&i| c.radius[i]).collect(),
        vel: v3(&h.vel),
        omega: v3(&h.omega),
        force: v3(&h.force),
        lengths: [cell.lx(), cell.ly(), cell.lid_z() - cell.bottom_z()],
        bottom_z: cell.bottom_z(),
        lid_z: cell.lid_z(),
    }
}

/// Records the state at every step a snapshot is due by the rule "every EVERY_STEPS
/// steps from the start".
struct Recorder {
    start: u64,
    states: HashMap<u64, State>,
}

impl RunObserver for Recorder {
    fn after_step(&mut self, cell: &ShearCell) -> bagnold::Result<()> {
        if (cell.sim().steps() - self.start).is_multiple_of(EVERY_STEPS) {
            self.states.insert(cell.sim().steps(), state(cell));
        }
        Ok(())
    }
}

/// One decoded array: its VTK type, components and raw value bytes.
struct Array {
    ty: String,
    components: usize,
    bytes: Vec<u8>,
}

fn decode(node: roxmltree::Node) -> Array {
    assert_eq!(node.attribute("format"), Some("binary"));
    let text: String = node
        .text()
        .unwrap_or("")
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    let block = base64::engine::general_purpose::STANDARD
        .decode(text)
        .expect("base64");
    let count = u64::from_le_bytes(block[..8].try_into().unwrap()) as usize;
    assert_eq!(count, block.len() - 8, "the header's byte count");
    Array {
        ty: node.attribute("type").unwrap().to_string(),
        components: node
            .attribute("NumberOfComponents")
            .map_or(1, |c| c.parse().unwrap()),
        bytes: block[8..].to_vec(),
    }
}

impl Array {
    fn f64s(&self) -> Vec<f64> {
        assert_eq!(self.ty, "Float64");
        self.bytes
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect()
    }
    fn u32s(&self) -> Vec<u32> {
        assert_eq!(self.ty, "UInt32");
        self.bytes
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
            .collect()
    }
    fn i32s(&self) -> Vec<i32> {
        assert_eq!(self.ty, "Int32");
        self.bytes
            .chunks_exact(4)
            .map(|b| i32::from_le_bytes(b.try_into().unwrap()))
            .collect()
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Check one `.vtp` against the state it must hold.
fn check_vtp(path: &Path, s: &State) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "VTKFile");
    assert_eq!(root.attribute("type"), Some("PolyData"));
    assert_eq!(root.attribute("byte_order"), Some("LittleEndian"));
    assert_eq!(root.attribute("header_type"), Some("UInt64"));
    let n = s.id.len();
    let piece = doc.descendants().find(|x| x.has_tag_name("Piece")).unwrap();
    assert_eq!(
        piece.attribute("NumberOfPoints"),
        Some(n.to_string().as_str())
    );
    assert_eq!(
        piece.attribute("NumberOfVerts"),
        Some(n.to_string().as_str())
    );
    let arrays = |section: &str| -> HashMap<String, Array> {
        doc.descendants()
            .find(|x| x.has_tag_name(section))
            .unwrap_or_else(|| panic!("{section} in {}", path.display()))
            .children()
            .filter(|x| x.has_tag_name("DataArray"))
            .map(|x| (x.attribute("Name").unwrap().to_string(), decode(x)))
            .collect()
    };
    let points = arrays("Points");
    let p = &points["Points"];
    assert_eq!(p.components, 3);
    assert_eq!(bits(&p.f64s()), bits(&s.points), "positions");
    let pd = arrays("PointData");
    let mut names: Vec<_> = pd.keys().cloned().collect();
    names.sort();
    assert_eq!(
        names,
        [
            "angular_velocity_rad_per_s",
            "force_n",
            "id",
            "kind",
            "radius_m",
            "velocity_m_per_s"
        ]
    );
    assert_eq!(pd["id"].u32s(), s.id);
    assert_eq!(pd["kind"].ty, "UInt8");
    assert_eq!(pd["kind"].bytes, s.kind);
    assert!(s.kind.iter().all(|&k| k <= 2) && s.kind.contains(&0));
    for (name, want, comps) in [
        ("radius_m", &s.radius, 1),
        ("velocity_m_per_s", &s.vel, 3),
        ("angular_velocity_rad_per_s", &s.omega, 3),
        ("force_n", &s.force, 3),
    ] {
        let a = &pd[name];
        assert_eq!(a.components, comps, "{name}");
        assert_eq!(a.f64s().len(), n * comps, "{name} length");
        assert_eq!(bits(&a.f64s()), bits(want), "{name}");
    }
    let verts = arrays("Verts");
    assert_eq!(
        verts["connectivity"].i32s(),
        (0..n as i32).collect::<Vec<_>>()
    );
    assert_eq!(verts["offsets"].i32s(), (1..=n as i32).collect::<Vec<_>>());
    let fd = arrays("FieldData");
    let one = |name: &str| {
        let v = fd[name].f64s();
        assert_eq!(v.len(), 1, "{name}");
        v[0]
    };
    assert_eq!(bits(&fd["cell_lengths_m"].f64s()), bits(&s.lengths));
    assert_eq!(one("bottom_z_m").to_bits(), s.bottom_z.to_bits());
    assert_eq!(one("lid_z_m").to_bits(), s.lid_z.to_bits());
    assert_eq!(one("time_s").to_bits(), s.time_s.to_bits());
    assert_eq!(one("strain").to_bits(), s.strain.to_bits());
}

#[test]
fn snapshots_hold_the_state_and_the_collection_indexes_them() {
    let profile = small();
    let settings = profile.run_settings();
    let dir = tempfile::tempdir().unwrap();

    // The same run, without snapshots: the reference bits.
    let mut plain = ShearCell::new(&profile.cell_spec()).unwrap();
    let (plain_summary, plain_samples) = run_to_steady(&mut plain, &settings, |_, _| {}).unwrap();

    let mut cell = ShearCell::new(&profile.cell_spec()).unwrap();
    let mut results = ResultSet::open(dir.path()).unwrap();
    let mut recorder = Recorder {
        start: cell.sim().steps(),
        states: HashMap::new(),
    };
    recorder.states.insert(cell.sim().steps(), state(&cell));
    let mut snaps = Snapshots::start(&mut results, Every::steps(EVERY_STEPS), &cell).unwrap();
    let (summary, samples) =
        run_observed(&mut cell, &settings, &mut (&mut snaps, &mut recorder)).unwrap();
    recorder.states.insert(cell.sim().steps(), state(&cell));
    snaps.finish(&cell).unwrap();
    results.finish().unwrap();

    // Observing changed nothing.
    assert_eq!(timeseries_csv(&samples), timeseries_csv(&plain_samples));
    let strip = |s: &bagnold::shear::run::Summary| {
        let mut v = serde_json::to_value(s).unwrap();
        for k in ["wall_s", "particle_steps_per_s"] {
            v.as_object_mut().unwrap().remove(k);
        }
        v.to_string()
    };
    assert_eq!(strip(&summary), strip(&plain_summary));

    // The collection: one data set per due step plus the start and the end, in order.
    let steps = cell.sim().steps();
    let mut due: Vec<u64> = (recorder.start..=steps)
        .step_by(EVERY_STEPS as usize)
        .collect();
    if due.last() != Some(&steps) {
        due.push(steps);
    }
    assert!(due.len() >= 4, "a run long enough for a series: {due:?}");
    let text = std::fs::read_to_string(dir.path().join(COLLECTION)).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    assert_eq!(doc.root_element().attribute("type"), Some("Collection"));
    let sets: Vec<(f64, String)> = doc
        .descendants()
        .filter(|x| x.has_tag_name("DataSet"))
        .map(|x| {
            (
                x.attribute("timestep").unwrap().parse().unwrap(),
                x.attribute("file").unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(sets.len(), due.len(), "{sets:?}");
    let manifest = std::fs::read_to_string(dir.path().join("manifest.json")).unwrap();
    let listed: Vec<String> = serde_json::from_str::<serde_json::Value>(&manifest).unwrap()
        ["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap().to_string())
        .collect();
    let on_disk = std::fs::read_dir(dir.path().join("snapshots"))
        .unwrap()
        .count();
    assert_eq!(on_disk, due.len());
    assert!(listed.contains(&COLLECTION.to_string()));
    for (k, ((t, file), step)) in sets.iter().zip(&due).enumerate() {
        assert_eq!(file, &format!("snapshots/step-{step:09}.vtp"));
        assert!(listed.contains(file), "{file} not in the manifest");
        if k > 0 {
            assert!(*t > sets[k - 1].0, "times increase: {sets:?}");
        }
        let s = &recorder.states[step];
        assert_eq!(t.to_bits(), s.time_s.to_bits(), "{file}: time");
        check_vtp(&dir.path().join(file), s);
    }
}

#[test]
fn the_snapshot_keys_are_checked_by_name() {
    let text = std::fs::read_to_string("profiles/seed-dense.toml").unwrap();
    let err = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        profile::parse(&text, &sets).unwrap_err().to_string()
    };
    for bad in ["0", "-1", "nan", "inf", "1e-9"] {
        let e = err(&[&format!("output.snapshots_every_strain={bad}")]);
        assert!(e.contains("output.snapshots_every_strain"), "{bad}: {e}");
    }
    let e = err(&["output.snapshots_every_steps=0"]);
    assert!(
        e.contains("output.snapshots_every_steps") && e.contains(">= 1"),
        "{e}"
    );
    let e = err(&["output.snapshots_every_steps=-5"]);
    assert!(e.contains("output.snapshots_every_steps"), "{e}");
    let ok = profile::parse(&text, &["output.snapshots_every_strain=0.5".into()]).unwrap();
    assert_eq!(ok.snapshots(), Some(Every::strain(0.5)));
    let both = [
        "output.snapshots_every_strain=0.5".to_string(),
        "output.snapshots_every_steps=100".to_string(),
    ];
    let both = profile::parse(&text, &both).unwrap().snapshots().unwrap();
    assert_eq!((both.strain, both.steps), (Some(0.5), Some(100)));
    // Written out and read back the same; off by default and then not written at all.
    assert_eq!(profile::parse(&ok.to_toml_string(), &[]).unwrap(), ok);
    let off = profile::parse(&text, &[]).unwrap();
    assert_eq!(off.snapshots(), None);
    assert!(!off.to_toml_string().contains("snapshots"));
}

#[test]
fn a_strain_interval_writes_one_snapshot_per_interval_crossed() {
    let profile = small();
    let dir = tempfile::tempdir().unwrap();
    let mut cell = ShearCell::new(&profile.cell_spec()).unwrap();
    let start = cell.strain();
    let mut results = ResultSet::open(dir.path()).unwrap();
    let mut snaps = Snapshots::start(&mut results, Every::strain(0.1), &cell).unwrap();
    run_observed(&mut cell, &profile.run_settings(), &mut snaps).unwrap();
    let end = cell.strain();
    let strains: Vec<f64> = snaps
        .series()
        .iter()
        .map(|(_, file)| {
            let text = std::fs::read_to_string(dir.path().join(file)).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap();
            let node = doc
                .descendants()
                .find(|x| x.attribute("Name") == Some("strain"))
                .unwrap();
            decode(node).f64s()[0]
        })
        .collect();
    snaps.finish(&cell).unwrap();
    // The start, then the first step at or past each 0.1 of strain the run crossed.
    let crossed = ((end - start) / 0.1).floor() as usize;
    assert_eq!(strains.len(), 1 + crossed, "{strains:?} up to {end}");
    for (k, s) in strains.iter().enumerate() {
        assert_eq!(((s - start) / 0.1).floor() as usize, k, "{strains:?}");
    }
}

/// `bagnold run` and `bagnold target` write the series into their result sets: every file
/// the collection names exists and is in the manifest, and so is the collection.
#[test]
fn run_and_target_write_snapshots_into_their_result_sets() {
    for command in [
        &["run"][..],
        &["target", "--void-ratio", "0.9", "--max-trials", "1"],
    ] {
        let dir = tempfile::tempdir().unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_bagnold"))
            .args(command)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .arg("profiles/seed-dense.toml")
            .args(["--set", "cell.particles=300", "--set", "cell.lx_d=6"])
            .args(["--set", "cell.ly_d=6", "--set", "measure.min_strain=0.1"])
            .args(["--set", "measure.max_strain=0.35", "--quiet"])
            .args(["--set", "output.snapshots_every_strain=0.1", "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        // Stopped at max_strain, or out of trials: results written, exit 4.
        assert_eq!(o.status.code(), Some(4), "{command:?}: {o:?}");
        let manifest = std::fs::read_to_string(dir.path().join("manifest.json")).unwrap();
        let text = std::fs::read_to_string(dir.path().join(COLLECTION)).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let files: Vec<&str> = doc
            .descendants()
            .filter_map(|x| x.attribute("file"))
            .collect();
        // The start, 0.1, 0.2, 0.3 and the end.
        assert_eq!(files.len(), 5, "{command:?}: {files:?}");
        for f in files.iter().chain([&COLLECTION]) {
            assert!(dir.path().join(f).is_file(), "{command:?}: {f}");
            assert!(manifest.contains(&format!("\"{f}\"")), "{command:?}: {f}");
        }
    }
}
