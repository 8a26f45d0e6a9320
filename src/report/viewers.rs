//! Files for particle viewers: takes a packing ([`Geometry`]) and one or more solved states
//! ([`Frame`]s) and writes them as VTK XML (`.vtu`, `.vtp`) for ParaView, as a LAMMPS dump (with
//! a "dump local" companion for the contacts), a LAMMPS data file or extended XYZ for OVITO.
//!
//! Every format holds the particles in input order (ids from 1 in the LAMMPS and XYZ files, from
//! 0 in VTK) at their reference centres, with radius and displacement, and, where the format has
//! room for them, the contacts in canonical edge order with their state, reaction and
//! elongation. A state is written as a number, the same in every format: its position in
//! [`state_names`] plus one (1 solid, 2 broken, 3 undecided, 4 overlap, 5
//! in_group). `docs/reference.md`
//! says what each viewer shows and how to open the files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::analysis::State;
use crate::error::{Error, Result};
use crate::report::output::Contact;
use crate::report::output::Outcome;

/// The states every file declares, in the order of their numbers (from 1); a state outside
/// this list is numbered after them.
const KNOWN_STATES: [State; 5] = [
    State::Solid,
    State::Broken,
    State::Undecided,
    State::Overlap,
    State::InGroup,
];

/// A viewer format, chosen by the file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `.vtu`: a VTK XML unstructured grid, the contacts as line cells.
    Vtu,
    /// `.vtp`: VTK XML poly data, the contacts as lines.
    Vtp,
    /// `.dump`: a LAMMPS dump of the particles, one snapshot a frame, and beside it a
    /// `.bonds.dump` "dump local" file of the contacts.
    Dump,
    /// `.data`: a LAMMPS data file: the particles and the contacts as bonds typed by state.
    Data,
    /// `.xyz`: extended XYZ, the particles only, one block a frame.
    Xyz,
}

impl Format {
    /// Every format with its extension.
    pub const ALL: [(Format, &'static str); 5] = [
        (Format::Vtu, "vtu"),
        (Format::Vtp, "vtp"),
        (Format::Dump, "dump"),
        (Format::Data, "data"),
        (Format::Xyz, "xyz"),
    ];

    /// The format of `path` by its extension (case-insensitive).
    pub fn of_path(path: &Path) -> Result<Format> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        Format::ALL
            .iter()
            .find(|(_, e)| Some(*e) == extension.as_deref())
            .map(|(f, _)| *f)
            .ok_or_else(|| Error::Io {
                path: path.display().to_string(),
                message: "unknown viewer format: the name must end in .vtu, .vtp, .dump, .data \
                          or .xyz"
                    .into(),
            })
    }
}

/// The packing the frames are about: reference centres, radii and boundary groups.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// The scene's name, if any.
    pub name: Option<String>,
    /// Centres in input order.
    pub centres: Vec<[f64; 2]>,
    /// Radii.
    pub radii: Vec<f64>,
    /// The boundary group of each particle; `None` for interior ones.
    pub group_of: Vec<Option<usize>>,
    /// The groups' names, in scene order.
    pub group_names: Vec<String>,
}

impl Geometry {
    /// The geometry of a solved or checked scene.
    pub fn of(outcome: &Outcome) -> Geometry {
        let built = &outcome.built;
        Geometry {
            name: outcome.report.name.clone(),
            centres: built.packing.centres.iter().map(|c| [c.x, c.y]).collect(),
            radii: built.packing.radii.clone(),
            group_of: built.boundary.group_of.clone(),
            group_names: built
                .boundary
                .groups
                .iter()
                .map(|g| g.name.clone())
                .collect(),
        }
    }

    /// `[xmin, xmax, ymin, ymax]` of the disks (centres padded by the largest radius).
    fn bounds(&self) -> [f64; 4] {
        let pad = self.radii.iter().copied().fold(0.0, f64::max);
        let mut b = [f64::MAX, f64::MIN, f64::MAX, f64::MIN];
        for c in &self.centres {
            b = [
                b[0].min(c[0]),
                b[1].max(c[0]),
                b[2].min(c[1]),
                b[3].max(c[1]),
            ];
        }
        if self.centres.is_empty() {
            b = [0.0; 4];
        }
        [b[0] - pad, b[1] + pad, b[2] - pad, b[3] + pad]
    }
}

/// One solved state of the packing: a load step, or the final answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The load step it is (from 1); the LAMMPS timestep and the VTK series number.
    pub step: usize,
    /// The fraction of the wall motion applied.
    pub fraction: f64,
    /// Displacement of every particle.
    pub displacements: Vec<[f64; 2]>,
    /// Every contact in canonical edge order.
    pub contacts: Vec<Contact>,
}

/// The frames of a run: one a load step (`[effects] steps`) when the run kept them
/// ([`Outcome::step_answers`]), else one, the final answer at the full wall motion. Fails when
/// the run has no solution or no contact rows.
pub fn frames_of(outcome: &Outcome) -> Result<Vec<Frame>> {
    let report = &outcome.report;
    let (Some(u), Some(contacts)) = (&report.displacements, &report.contacts) else {
        return Err(Error::Io {
            path: String::new(),
            message: format!(
                "the run ended {} with no solution to write",
                report.status.word()
            ),
        });
    };
    if !outcome.step_answers.is_empty() {
        return Ok(outcome
            .step_answers
            .iter()
            .map(|a| Frame {
                step: a.step,
                fraction: a.fraction,
                displacements: a.displacements.clone(),
                contacts: a.contacts.clone(),
            })
            .collect());
    }
    Ok(vec![Frame {
        step: report.steps.as_ref().map_or(1, Vec::len).max(1),
        fraction: 1.0,
        displacements: u.clone(),
        contacts: contacts.clone(),
    }])
}

/// The state names in the order of their numbers: the four every file declares, then any
/// other state the frames hold.
pub fn state_names(frames: &[Frame]) -> Vec<&'static str> {
    let mut names: Vec<&'static str> = KNOWN_STATES.iter().map(|s| s.word()).collect();
    for c in frames.iter().flat_map(|f| &f.contacts) {
        if !names.contains(&c.state.word()) {
            names.push(c.state.word());
        }
    }
    names
}

/// The number a state is written as (from 1).
fn state_code(names: &[&str], state: State) -> usize {
    names.iter().position(|n| *n == state.word()).unwrap_or(0) + 1
}

/// Writes `frames` of `geometry` to `path` in the format its extension names; returns the files
/// written (a `.dump` writes a `.bonds.dump` beside it; VTK with several frames writes one file
/// a frame, `NAME.STEP.vtu`, beside `path`, which holds the last).
pub fn write(path: &Path, geometry: &Geometry, frames: &[Frame]) -> Result<Vec<PathBuf>> {
    let format = Format::of_path(path)?;
    let failed = |message: String| Error::Io {
        path: path.display().to_string(),
        message,
    };
    let Some(last) = frames.last() else {
        return Err(failed("no frame to write".into()));
    };
    let n = geometry.centres.len();
    if geometry.radii.len() != n || geometry.group_of.len() != n {
        return Err(failed("the geometry's arrays differ in length".into()));
    }
    for f in frames {
        if f.displacements.len() != n {
            return Err(failed(format!(
                "frame {} has {} displacements for {n} particles",
                f.step,
                f.displacements.len()
            )));
        }
        if let Some(c) = f.contacts.iter().find(|c| c.i >= n || c.j >= n) {
            return Err(failed(format!(
                "frame {} has the contact ({}, {}) of a particle out of range",
                f.step, c.i, c.j
            )));
        }
    }
    let names = state_names(frames);
    let mut written = Vec::new();
    match format {
        Format::Vtu | Format::Vtp => {
            if frames.len() > 1 {
                for f in frames {
                    let series = series_path(path, f.step);
                    write_vtk(&series, format, geometry, f, &names)?;
                    written.push(series);
                }
            }
            write_vtk(path, format, geometry, last, &names)?;
        }
        Format::Dump => {
            save(path, &lammps_dump(geometry, frames))?;
            let bonds = bonds_path(path);
            save(&bonds, &lammps_dump_local(geometry, frames, &names))?;
            written.push(bonds);
        }
        Format::Data => save(path, &lammps_data(geometry, last, &names))?,
        Format::Xyz => save(path, &extended_xyz(geometry, frames))?,
    }
    written.insert(0, path.to_path_buf());
    Ok(written)
}

/// Writes the final answer of `outcome` to `path` ([`frames_of`], [`write()`]).
pub fn write_outcome(outcome: &Outcome, path: &Path) -> Result<Vec<PathBuf>> {
    Format::of_path(path)?;
    let frames = frames_of(outcome).map_err(|e| match e {
        Error::Io { message, .. } => Error::Io {
            path: path.display().to_string(),
            message,
        },
        other => other,
    })?;
    write(path, &Geometry::of(outcome), &frames)
}

/// The "dump local" companion of a `.dump` file: `NAME.bonds.dump`.
pub fn bonds_path(dump: &Path) -> PathBuf {
    dump.with_extension("bonds.dump")
}

/// The file of one frame of a VTK series: `NAME.STEP.EXT`.
fn series_path(path: &Path, step: usize) -> PathBuf {
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("vtu");
    path.with_extension(format!("{step}.{extension}"))
}

fn save(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// A LAMMPS type label: no whitespace, `#` or `*`, and not starting with a digit.
fn label(name: &str) -> String {
    let mut text: String = name
        .chars()
        .map(|c| {
            if c.is_whitespace() || c == '#' || c == '*' {
                '_'
            } else {
                c
            }
        })
        .collect();
    if text.is_empty() || text.starts_with(|c: char| c.is_ascii_digit()) {
        text.insert(0, 'g');
    }
    text
}

/// The particle type names (interior first, then the groups) and the type of each particle
/// (from 1).
fn particle_types(geometry: &Geometry) -> (Vec<String>, Vec<usize>) {
    let mut names = vec!["interior".to_string()];
    names.extend(geometry.group_names.iter().map(|g| label(g)));
    let types = geometry
        .group_of
        .iter()
        .map(|g| g.map_or(1, |g| g + 2))
        .collect();
    (names, types)
}

/// The three box lines of LAMMPS: the disks' extent, and one largest diameter in z.
fn box_lines(geometry: &Geometry) -> [(f64, f64); 3] {
    let [xmin, xmax, ymin, ymax] = geometry.bounds();
    let pad = geometry.radii.iter().copied().fold(0.0, f64::max).max(0.5);
    [(xmin, xmax), (ymin, ymax), (-pad, pad)]
}

/// The particles of every frame as a LAMMPS dump (`dump custom`): `id type x y z radius` and
/// the displacement in columns OVITO maps to its `Displacement` property.
pub fn lammps_dump(geometry: &Geometry, frames: &[Frame]) -> String {
    let (_, types) = particle_types(geometry);
    let mut s = String::new();
    for f in frames {
        let _ = writeln!(s, "ITEM: TIMESTEP\n{}", f.step);
        let _ = writeln!(s, "ITEM: NUMBER OF ATOMS\n{}", geometry.centres.len());
        write_box(&mut s, geometry);
        s.push_str(
            "ITEM: ATOMS id type x y z radius Displacement.X Displacement.Y Displacement.Z\n",
        );
        for (i, c) in geometry.centres.iter().enumerate() {
            let u = f.displacements[i];
            let _ = writeln!(
                s,
                "{} {} {:e} {:e} 0 {:e} {:e} {:e} 0",
                i + 1,
                types[i],
                c[0],
                c[1],
                geometry.radii[i],
                u[0],
                u[1]
            );
        }
    }
    s
}

fn write_box(s: &mut String, geometry: &Geometry) {
    s.push_str("ITEM: BOX BOUNDS ff ff ff\n");
    for (lo, hi) in box_lines(geometry) {
        let _ = writeln!(s, "{lo:e} {hi:e}");
    }
}

/// The contacts of every frame as a LAMMPS "dump local" file of bonds: the two particle ids,
/// the state's number (the bond type), the reaction, the elongation and the tangential
/// displacement.
pub fn lammps_dump_local(geometry: &Geometry, frames: &[Frame], names: &[&str]) -> String {
    let mut s = String::new();
    for f in frames {
        let _ = writeln!(s, "ITEM: TIMESTEP\n{}", f.step);
        let _ = writeln!(s, "ITEM: NUMBER OF BONDS\n{}", f.contacts.len());
        write_box(&mut s, geometry);
        s.push_str("ITEM: BONDS atom1 atom2 type reaction elongation tangential\n");
        for c in &f.contacts {
            let _ = writeln!(
                s,
                "{} {} {} {:e} {:e} {:e}",
                c.i + 1,
                c.j + 1,
                state_code(names, c.state),
                c.reaction,
                c.elongation,
                c.tangential
            );
        }
    }
    s
}

/// A LAMMPS data file (`atom_style hybrid sphere bond`): the particles at their reference
/// centres with their diameters and group types, the contacts of `frame` as bonds typed by
/// state, with type labels. The format has no column for displacements or bond forces.
pub fn lammps_data(geometry: &Geometry, frame: &Frame, names: &[&str]) -> String {
    let (type_names, types) = particle_types(geometry);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "LAMMPS data file of granet: {} (step {}, fraction {})\n",
        geometry
            .name
            .as_deref()
            .unwrap_or("scene")
            .replace('\n', " "),
        frame.step,
        frame.fraction
    );
    let _ = writeln!(s, "{} atoms", geometry.centres.len());
    let _ = writeln!(s, "{} bonds", frame.contacts.len());
    let _ = writeln!(s, "{} atom types", type_names.len());
    let _ = writeln!(s, "{} bond types\n", names.len());
    for ((lo, hi), axis) in box_lines(geometry).iter().zip(["x", "y", "z"]) {
        let _ = writeln!(s, "{lo:e} {hi:e} {axis}lo {axis}hi");
    }
    s.push_str("\nAtom Type Labels\n\n");
    for (k, name) in type_names.iter().enumerate() {
        let _ = writeln!(s, "{} {name}", k + 1);
    }
    s.push_str("\nBond Type Labels\n\n");
    for (k, name) in names.iter().enumerate() {
        let _ = writeln!(s, "{} {name}", k + 1);
    }
    // hybrid columns: id type x y z, then sphere's diameter density, then bond's molecule id.
    s.push_str("\nAtoms # hybrid sphere bond\n\n");
    for (i, c) in geometry.centres.iter().enumerate() {
        let _ = writeln!(
            s,
            "{} {} {:e} {:e} 0 {:e} 1 1",
            i + 1,
            types[i],
            c[0],
            c[1],
            2.0 * geometry.radii[i]
        );
    }
    s.push_str("\nBonds\n\n");
    for (e, c) in frame.contacts.iter().enumerate() {
        let _ = writeln!(
            s,
            "{} {} {} {}",
            e + 1,
            state_code(names, c.state),
            c.i + 1,
            c.j + 1
        );
    }
    s
}

/// Extended XYZ, one block a frame: the group name as species, position, radius, displacement
/// and id; the frame's step and fraction in the comment line. Contacts have no place here.
pub fn extended_xyz(geometry: &Geometry, frames: &[Frame]) -> String {
    let (type_names, types) = particle_types(geometry);
    let [xmin, xmax, ymin, ymax] = geometry.bounds();
    let mut s = String::new();
    for f in frames {
        let _ = writeln!(s, "{}", geometry.centres.len());
        let _ = writeln!(
            s,
            "Properties=species:S:1:pos:R:3:radius:R:1:displacement:R:3:id:I:1 \
             Lattice=\"{:e} 0 0 0 {:e} 0 0 0 1\" Origin=\"{xmin:e} {ymin:e} -0.5\" \
             pbc=\"F F F\" step={} fraction={:e}",
            xmax - xmin,
            ymax - ymin,
            f.step,
            f.fraction
        );
        for (i, c) in geometry.centres.iter().enumerate() {
            let u = f.displacements[i];
            let _ = writeln!(
                s,
                "{} {:e} {:e} 0 {:e} {:e} {:e} 0 {}",
                type_names[types[i] - 1],
                c[0],
                c[1],
                geometry.radii[i],
                u[0],
                u[1],
                i + 1
            );
        }
    }
    s
}

/// One frame as a VTK XML file (vtkio): the particles as points with `id`, `radius`,
/// `displacement` and `group` (-1 interior), the contacts as line cells with `state`,
/// `reaction`, `elongation` and `tangential`.
fn write_vtk(
    path: &Path,
    format: Format,
    geometry: &Geometry,
    frame: &Frame,
    names: &[&str],
) -> Result<()> {
    use vtkio::model::{
        Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, PolyDataPiece,
        UnstructuredGridPiece, Version, VertexNumbers, Vtk,
    };
    let points: Vec<f64> = geometry
        .centres
        .iter()
        .flat_map(|c| [c[0], c[1], 0.0])
        .collect();
    let connectivity: Vec<u64> = frame
        .contacts
        .iter()
        .flat_map(|c| [c.i as u64, c.j as u64])
        .collect();
    let offsets: Vec<u64> = (1..=frame.contacts.len() as u64).map(|k| 2 * k).collect();
    let lines = VertexNumbers::XML {
        connectivity,
        offsets,
    };
    let column = |f: fn(&Contact) -> f64| frame.contacts.iter().map(f).collect::<Vec<f64>>();
    let data = Attributes {
        point: vec![
            Attribute::scalars("id", 1)
                .with_data((0..geometry.centres.len() as i64).collect::<Vec<_>>()),
            Attribute::scalars("radius", 1).with_data(geometry.radii.clone()),
            Attribute::vectors("displacement").with_data(
                frame
                    .displacements
                    .iter()
                    .flat_map(|u| [u[0], u[1], 0.0])
                    .collect::<Vec<f64>>(),
            ),
            Attribute::scalars("group", 1).with_data(
                geometry
                    .group_of
                    .iter()
                    .map(|g| g.map_or(-1, |g| g as i64))
                    .collect::<Vec<_>>(),
            ),
        ],
        cell: vec![
            Attribute::scalars("state", 1).with_data(
                frame
                    .contacts
                    .iter()
                    .map(|c| state_code(names, c.state) as i64)
                    .collect::<Vec<_>>(),
            ),
            Attribute::scalars("reaction", 1).with_data(column(|c| c.reaction)),
            Attribute::scalars("elongation", 1).with_data(column(|c| c.elongation)),
            Attribute::scalars("tangential", 1).with_data(column(|c| c.tangential)),
        ],
    };
    let piece: DataSet = match format {
        Format::Vtp => DataSet::inline(PolyDataPiece {
            points: points.into(),
            verts: None,
            lines: Some(lines),
            polys: None,
            strips: None,
            data,
        }),
        _ => DataSet::inline(UnstructuredGridPiece {
            points: points.into(),
            cells: Cells {
                cell_verts: lines,
                types: vec![CellType::Line; frame.contacts.len()],
            },
            data,
        }),
    };
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        title: geometry.name.clone().unwrap_or_default(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: piece,
    };
    let mut text = Vec::new();
    vtk.write_xml(&mut text).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: format!("VTK: {e}"),
    })?;
    std::fs::write(path, text).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
