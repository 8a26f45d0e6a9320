//! The viewer files (`granet::viewers`, `granet run --write`) read back with the same particles,
//! contacts and values as the report: VTK through vtkio's reader, the LAMMPS and XYZ text
//! through small parsers here.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use granet::output::Contact;
use granet::viewers::{self, Frame, Geometry};
use granet::{Scene, ShearBox};
use vtkio::model::{Attribute, DataSet, Piece, VertexNumbers, Vtk};

fn solved() -> granet::Outcome {
    let mut scene = Scene::default_scene();
    scene.packing = ShearBox {
        nx: 6,
        ny: 6,
        ..ShearBox::default()
    }
    .packing();
    granet::run_detailed(&scene).expect("the box solves")
}

fn scratch(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("viewers-{test}"));
    std::fs::create_dir_all(&dir).expect("create the scratch directory");
    dir
}

/// The number every file gives a state.
fn code(c: &Contact) -> usize {
    viewers::state_names(&[])
        .iter()
        .position(|n| *n == c.state.word())
        .expect("a known state")
        + 1
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

/// The point and cell arrays of a VTK file, by name, as f64.
struct VtkArrays {
    points: Vec<f64>,
    lines: Vec<[usize; 2]>,
    point: HashMap<String, Vec<f64>>,
    cell: HashMap<String, Vec<f64>>,
}

fn read_vtk(path: &Path) -> VtkArrays {
    let vtk = Vtk::import(path).expect("vtkio reads the file");
    let (points, verts, data) = match vtk.data {
        DataSet::UnstructuredGrid { pieces, .. } => match pieces.into_iter().next() {
            Some(Piece::Inline(p)) => (p.points, p.cells.cell_verts, p.data),
            _ => panic!("one inline piece"),
        },
        DataSet::PolyData { pieces, .. } => match pieces.into_iter().next() {
            Some(Piece::Inline(p)) => (p.points, p.lines.expect("lines"), p.data),
            _ => panic!("one inline piece"),
        },
        _ => panic!("an unstructured grid or poly data"),
    };
    let lines = match verts {
        VertexNumbers::XML {
            connectivity,
            offsets,
        } => {
            assert!(offsets
                .iter()
                .enumerate()
                .all(|(k, &o)| o == 2 * (k as u64 + 1)));
            connectivity
                .chunks(2)
                .map(|c| [c[0] as usize, c[1] as usize])
                .collect()
        }
        VertexNumbers::Legacy { vertices, .. } => vertices
            .chunks(3)
            .map(|c| [c[1] as usize, c[2] as usize])
            .collect(),
    };
    let named = |list: Vec<Attribute>| {
        list.into_iter()
            .filter_map(|a| match a {
                Attribute::DataArray(d) => Some((d.name, d.data.cast_into::<f64>()?)),
                Attribute::Field { .. } => None,
            })
            .collect::<HashMap<_, _>>()
    };
    VtkArrays {
        points: points.cast_into::<f64>().expect("points"),
        lines,
        point: named(data.point),
        cell: named(data.cell),
    }
}

#[test]
fn vtu_and_vtp_hold_every_particle_and_contact() {
    let outcome = solved();
    let report = &outcome.report;
    let u = report.displacements.as_ref().unwrap();
    let contacts = report.contacts.as_ref().unwrap();
    let geometry = Geometry::of(&outcome);
    let dir = scratch("vtk");
    for name in ["net.vtu", "net.vtp"] {
        let path = dir.join(name);
        let written = viewers::write_outcome(&outcome, &path).expect("written");
        assert_eq!(written, vec![path.clone()]);
        let v = read_vtk(&path);
        assert_eq!(v.points.len(), 3 * geometry.centres.len());
        assert_eq!(v.lines.len(), contacts.len());
        for (i, c) in geometry.centres.iter().enumerate() {
            assert_eq!(&v.points[3 * i..3 * i + 3], &[c[0], c[1], 0.0]);
            assert_eq!(v.point["radius"][i], geometry.radii[i]);
            assert_eq!(v.point["id"][i], i as f64);
            assert_eq!(&v.point["displacement"][3 * i..3 * i + 2], &u[i]);
            let group = geometry.group_of[i].map_or(-1.0, |g| g as f64);
            assert_eq!(v.point["group"][i], group);
        }
        for (e, c) in contacts.iter().enumerate() {
            assert_eq!(v.lines[e], [c.i, c.j]);
            assert_eq!(v.cell["state"][e], code(c) as f64);
            assert_eq!(v.cell["reaction"][e], c.reaction);
            assert_eq!(v.cell["elongation"][e], c.elongation);
            assert_eq!(v.cell["tangential"][e], c.tangential);
        }
    }
}

/// One snapshot of a dump: its timestep, the columns and the rows.
type Snapshot = (usize, Vec<String>, Vec<Vec<f64>>);

/// The blocks of a LAMMPS dump (`ITEM:` headers): per snapshot, the timestep and the rows under
/// the last item, with that item's column names.
fn read_dump(text: &str) -> Vec<Snapshot> {
    let mut frames = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        assert_eq!(line, "ITEM: TIMESTEP");
        let step: usize = lines.next().unwrap().trim().parse().unwrap();
        let count_item = lines.next().unwrap();
        assert!(count_item.starts_with("ITEM: NUMBER OF "), "{count_item}");
        let count: usize = lines.next().unwrap().trim().parse().unwrap();
        assert!(lines.next().unwrap().starts_with("ITEM: BOX BOUNDS"));
        for _ in 0..3 {
            let bounds: Vec<f64> = lines
                .next()
                .unwrap()
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            assert!(bounds.len() == 2 && bounds[0] < bounds[1]);
        }
        let header = lines.next().unwrap();
        let columns: Vec<String> = header
            .split_whitespace()
            .skip(2)
            .map(String::from)
            .collect();
        let rows = (0..count)
            .map(|_| {
                lines
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(|x| x.parse().unwrap())
                    .collect()
            })
            .collect();
        frames.push((step, columns, rows));
    }
    frames
}

#[test]
fn the_lammps_dump_and_its_bonds_hold_every_particle_and_contact() {
    let outcome = solved();
    let report = &outcome.report;
    let u = report.displacements.as_ref().unwrap();
    let contacts = report.contacts.as_ref().unwrap();
    let geometry = Geometry::of(&outcome);
    let path = scratch("dump").join("net.dump");
    let written = viewers::write_outcome(&outcome, &path).expect("written");
    let bonds = scratch("dump").join("net.bonds.dump");
    assert_eq!(written, vec![path.clone(), bonds.clone()]);

    let atoms = read_dump(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(atoms.len(), 1);
    let (step, columns, rows) = &atoms[0];
    assert_eq!(*step, 1);
    let col = |name: &str| columns.iter().position(|c| c == name).expect(name);
    assert_eq!(rows.len(), geometry.centres.len());
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[col("id")], (i + 1) as f64);
        assert_eq!(row[col("x")], geometry.centres[i][0]);
        assert_eq!(row[col("y")], geometry.centres[i][1]);
        assert_eq!(row[col("radius")], geometry.radii[i]);
        assert_eq!(row[col("Displacement.X")], u[i][0]);
        assert_eq!(row[col("Displacement.Y")], u[i][1]);
        let kind = geometry.group_of[i].map_or(1, |g| g + 2);
        assert_eq!(row[col("type")], kind as f64);
    }

    let local = read_dump(&std::fs::read_to_string(&bonds).unwrap());
    let (_, columns, rows) = &local[0];
    assert_eq!(
        columns,
        &[
            "atom1",
            "atom2",
            "type",
            "reaction",
            "elongation",
            "tangential"
        ]
    );
    assert_eq!(rows.len(), contacts.len());
    for (row, c) in rows.iter().zip(contacts) {
        assert_eq!(
            row[..3],
            [(c.i + 1) as f64, (c.j + 1) as f64, code(c) as f64]
        );
        assert!(row[3] == c.reaction && row[4] == c.elongation && row[5] == c.tangential);
    }
}

/// The words of each line of a section.
type Rows = Vec<Vec<String>>;

/// The sections of a LAMMPS data file: header counts, and each section's rows.
fn read_data(text: &str) -> (HashMap<String, usize>, HashMap<String, Rows>) {
    let mut counts = HashMap::new();
    let mut sections: HashMap<String, Rows> = HashMap::new();
    let mut current: Option<String> = None;
    for line in text.lines().skip(1) {
        let line = line.split('#').next().unwrap().trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        if words[0].chars().all(char::is_alphabetic) {
            current = Some(line.to_string());
            sections.entry(line.to_string()).or_default();
        } else if let Some(section) = &current {
            sections
                .get_mut(section)
                .unwrap()
                .push(words.iter().map(|w| w.to_string()).collect());
        } else if let Ok(n) = words[0].parse::<usize>() {
            counts.insert(words[1..].join(" "), n);
        }
    }
    (counts, sections)
}

#[test]
fn the_lammps_data_file_holds_the_particles_and_the_contacts_as_bonds() {
    let outcome = solved();
    let contacts = outcome.report.contacts.as_ref().unwrap();
    let geometry = Geometry::of(&outcome);
    let path = scratch("data").join("net.data");
    viewers::write_outcome(&outcome, &path).expect("written");
    let (counts, sections) = read_data(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(counts["atoms"], geometry.centres.len());
    assert_eq!(counts["bonds"], contacts.len());
    assert_eq!(counts["atom types"], 1 + geometry.group_names.len());
    assert_eq!(counts["bond types"], 5);
    let atoms = &sections["Atoms"];
    assert_eq!(atoms.len(), geometry.centres.len());
    for (i, row) in atoms.iter().enumerate() {
        let v: Vec<f64> = row.iter().map(|w| w.parse().unwrap()).collect();
        let kind = geometry.group_of[i].map_or(1, |g| g + 2);
        assert_eq!(
            v[..5],
            [
                (i + 1) as f64,
                kind as f64,
                geometry.centres[i][0],
                geometry.centres[i][1],
                0.0
            ]
        );
        assert_eq!(v[5], 2.0 * geometry.radii[i]);
    }
    let bonds = &sections["Bonds"];
    assert_eq!(bonds.len(), contacts.len());
    for (e, (row, c)) in bonds.iter().zip(contacts).enumerate() {
        let v: Vec<usize> = row.iter().map(|w| w.parse().unwrap()).collect();
        assert_eq!(v, [e + 1, code(c), c.i + 1, c.j + 1]);
    }
    let labels: Vec<&str> = sections["Bond Type Labels"]
        .iter()
        .map(|r| r[1].as_str())
        .collect();
    assert_eq!(
        labels,
        ["solid", "broken", "undecided", "overlap", "in_group"]
    );
    let groups: Vec<&str> = sections["Atom Type Labels"]
        .iter()
        .map(|r| r[1].as_str())
        .collect();
    assert_eq!(groups, ["interior", "bottom", "top", "left", "right"]);
}

/// Extended XYZ blocks: the comment line and the rows.
fn read_xyz(text: &str) -> Vec<(String, Rows)> {
    let mut lines = text.lines();
    let mut frames = Vec::new();
    while let Some(count) = lines.next() {
        let n: usize = count.trim().parse().unwrap();
        let comment = lines.next().unwrap().to_string();
        let rows = (0..n)
            .map(|_| {
                lines
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(String::from)
                    .collect()
            })
            .collect();
        frames.push((comment, rows));
    }
    frames
}

#[test]
fn extended_xyz_holds_every_particle() {
    let outcome = solved();
    let u = outcome.report.displacements.as_ref().unwrap();
    let geometry = Geometry::of(&outcome);
    let path = scratch("xyz").join("net.xyz");
    viewers::write_outcome(&outcome, &path).expect("written");
    let frames = read_xyz(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(frames.len(), 1);
    let (comment, rows) = &frames[0];
    assert!(comment.contains("Properties=species:S:1:pos:R:3:radius:R:1:displacement:R:3:id:I:1"));
    assert_eq!(rows.len(), geometry.centres.len());
    for (i, row) in rows.iter().enumerate() {
        let v: Vec<f64> = row[1..].iter().map(|w| w.parse().unwrap()).collect();
        let species = geometry.group_of[i].map_or("interior", |g| &geometry.group_names[g]);
        assert_eq!(row[0], species);
        assert_eq!(
            v,
            [
                geometry.centres[i][0],
                geometry.centres[i][1],
                0.0,
                geometry.radii[i],
                u[i][0],
                u[i][1],
                0.0,
                (i + 1) as f64
            ]
        );
    }
}

#[test]
fn several_frames_make_snapshots_blocks_and_a_vtk_series() {
    let outcome = solved();
    let geometry = Geometry::of(&outcome);
    let last = viewers::frames_of(&outcome).unwrap().remove(0);
    let frames: Vec<Frame> = (1..=3)
        .map(|step| {
            let f = step as f64 / 3.0;
            Frame {
                step,
                fraction: f,
                displacements: last
                    .displacements
                    .iter()
                    .map(|u| [f * u[0], f * u[1]])
                    .collect(),
                contacts: last.contacts.clone(),
            }
        })
        .collect();
    let dir = scratch("frames");
    let dump = viewers::write(&dir.join("steps.dump"), &geometry, &frames).unwrap();
    let atoms = read_dump(&std::fs::read_to_string(&dump[0]).unwrap());
    assert_eq!(atoms.iter().map(|a| a.0).collect::<Vec<_>>(), [1, 2, 3]);
    let x = atoms[0]
        .1
        .iter()
        .position(|c| c == "Displacement.X")
        .unwrap();
    for (a, f) in atoms.iter().zip(&frames) {
        assert!(a
            .2
            .iter()
            .zip(&f.displacements)
            .all(|(row, u)| row[x] == u[0]));
    }
    assert_eq!(
        read_dump(&std::fs::read_to_string(&dump[1]).unwrap()).len(),
        3
    );
    viewers::write(&dir.join("steps.xyz"), &geometry, &frames).unwrap();
    let blocks = read_xyz(&std::fs::read_to_string(dir.join("steps.xyz")).unwrap());
    assert_eq!(blocks.len(), 3);
    assert!(blocks[1].0.contains("step=2"));
    let series = viewers::write(&dir.join("steps.vtu"), &geometry, &frames).unwrap();
    let names: Vec<String> = series
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        ["steps.vtu", "steps.1.vtu", "steps.2.vtu", "steps.3.vtu"]
    );
    let second = read_vtk(&dir.join("steps.2.vtu"));
    assert!(close(
        second.point["displacement"][0],
        frames[1].displacements[0][0]
    ));
}

#[test]
fn bad_paths_and_mismatched_frames_are_errors_naming_the_file() {
    let outcome = solved();
    let err = viewers::write_outcome(&outcome, Path::new("net.vtk")).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("net.vtk: unknown viewer format"),
        "{err}"
    );
    let missing = scratch("bad").join("no/such/folder/net.xyz");
    let err = viewers::write_outcome(&outcome, &missing).unwrap_err();
    assert!(err.to_string().contains("no/such/folder/net.xyz"), "{err}");
    let geometry = Geometry::of(&outcome);
    let mut frame = viewers::frames_of(&outcome).unwrap().remove(0);
    frame.displacements.pop();
    let err = viewers::write(&scratch("bad").join("x.data"), &geometry, &[frame]).unwrap_err();
    assert!(err.to_string().contains("displacements for"), "{err}");
    let err = viewers::write(&scratch("bad").join("x.data"), &geometry, &[]).unwrap_err();
    assert!(err.to_string().contains("no frame"), "{err}");
}

#[test]
fn a_run_without_a_solution_has_nothing_to_write() {
    let scene = Scene::from_toml_str(INFEASIBLE).expect("the scene parses");
    let outcome = granet::run_detailed(&scene).expect("the run ends");
    assert_eq!(outcome.report.status, granet::Status::Infeasible);
    let path = scratch("infeasible").join("net.vtu");
    let err = viewers::write_outcome(&outcome, &path).unwrap_err();
    assert!(
        err.to_string()
            .contains("net.vtu: the run ended infeasible"),
        "{err}"
    );
    assert!(!path.exists());
}

/// Disk 0 between a left and a right wall that move towards each other by 0.1 each.
const INFEASIBLE: &str = r#"
[packing]
particles = [[0, 0, 0.5], [-1, 0, 0.5], [1, 0, 0.5], [0, 1, 0.5], [0, -1, 0.5]]
[contacts]
rule = "explicit"
edges = [[0, 1], [0, 2], [0, 3], [0, 4]]
[[groups]]
name = "left"
particles = [1]
translate = [0.1, 0.0]
[[groups]]
name = "right"
particles = [2]
translate = [-0.1, 0.0]
[[groups]]
name = "top"
particles = [3]
[[groups]]
name = "bottom"
particles = [4]
[model]
d = 1.0
delta = 0.75
"#;

#[cfg(feature = "cli")]
mod command_line {
    use std::process::Command;

    fn granet(args: &[&str]) -> std::process::Output {
        Command::new(env!("CARGO_BIN_EXE_granet"))
            .args(args)
            .output()
            .expect("the granet binary runs")
    }

    #[test]
    fn run_writes_every_file_asked_and_the_json_first() {
        let dir = super::scratch("cli");
        let file = |name: &str| dir.join(name).display().to_string();
        let out = granet(&[
            "run",
            "--out",
            &file("r.json"),
            "--write",
            &file("a.vtu"),
            "--write",
            &file("a.xyz"),
            "--write",
            &file("a.dump"),
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        for name in ["r.json", "a.vtu", "a.xyz", "a.dump", "a.bonds.dump"] {
            assert!(dir.join(name).is_file(), "{name} missing");
        }
        // An unknown extension fails before the solve, naming the file.
        let out = granet(&[
            "run",
            "--out",
            &file("never.json"),
            "--write",
            &file("a.vtk"),
        ]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("a.vtk: unknown viewer format"), "{err}");
        assert!(!dir.join("never.json").exists());
        // A file that cannot be written after the solve keeps the JSON and names the file.
        std::fs::create_dir_all(dir.join("taken.data")).unwrap();
        let out = granet(&[
            "run",
            "--out",
            &file("kept.json"),
            "--write",
            &file("taken.data"),
            "--write",
            &file("b.vtp"),
        ]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("taken.data"), "{err}");
        assert!(dir.join("kept.json").is_file() && dir.join("b.vtp").is_file());
    }

    #[test]
    fn an_infeasible_run_writes_no_file_and_keeps_its_exit_status() {
        let dir = super::scratch("cli-infeasible");
        let scene = dir.join("squeeze.toml");
        std::fs::write(&scene, super::INFEASIBLE).unwrap();
        let vtu = dir.join("squeeze.vtu");
        let out = granet(&[
            "run",
            &scene.display().to_string(),
            "--write",
            &vtu.display().to_string(),
        ]);
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("squeeze.vtu: not written"), "{err}");
        assert!(!vtu.exists());
    }
}

/// With load steps the run keeps every step's answer, and a dump holds one snapshot a step:
/// the fractions of the motion in order, the last one the reported answer.
#[test]
fn load_steps_give_one_frame_a_step() {
    let mut scene = Scene::default_scene();
    scene.packing = ShearBox {
        nx: 6,
        ny: 6,
        ..ShearBox::default()
    }
    .packing();
    scene.effects.steps = 3;
    let outcome = granet::run_detailed(&scene).expect("the box solves");
    let answers = &outcome.step_answers;
    assert_eq!(answers.len(), 3);
    let fractions: Vec<f64> = answers.iter().map(|a| a.fraction).collect();
    assert!((fractions[0] - 1.0 / 3.0).abs() < 1e-15 && (fractions[1] - 2.0 / 3.0).abs() < 1e-15);
    assert_eq!(fractions[2], 1.0);
    let last = answers.last().unwrap();
    assert_eq!(&last.contacts, outcome.report.contacts.as_ref().unwrap());
    assert_eq!(
        &last.displacements,
        outcome.report.displacements.as_ref().unwrap()
    );
    // The walls move with the fraction: the first step's boundary displacements are a third.
    let (first, full) = (&answers[0].displacements, &last.displacements);
    let top = outcome
        .built
        .boundary
        .groups
        .iter()
        .find(|g| g.name == "top")
        .unwrap();
    let member = top.members[0];
    assert!(full[member][0] > 0.0);
    assert!((first[member][0] * 3.0 - full[member][0]).abs() < 1e-12);
    let path = scratch("steps").join("net.dump");
    viewers::write_outcome(&outcome, &path).expect("written");
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.matches("ITEM: TIMESTEP").count(), 3);
}
