//! Particle snapshots as VTK XML unstructured grids (`.vtu`, inline base64 binary) with
//! DualSPHysics's array names, plus `.pvd` collections so ParaView opens a run as a time series.

use base64::Engine;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;
use surfzone_engine::particles::{Kind, Particles};

/// Which particles a snapshot holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subset {
    Fluid,
    Bound,
}

impl Subset {
    pub fn stem(self) -> &'static str {
        match self {
            Subset::Fluid => "PartFluid",
            Subset::Bound => "PartBound",
        }
    }
    fn takes(self, k: Kind) -> bool {
        (self == Subset::Fluid) == k.in_fluid_section()
    }
}

/// One base64 block: a UInt32 byte count, then the raw little-endian data (VTK's "binary").
fn encoded(bytes: &[u8]) -> String {
    let mut buf = Vec::with_capacity(bytes.len() + 4);
    buf.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
    buf.extend_from_slice(bytes);
    base64::engine::general_purpose::STANDARD.encode(buf)
}

fn array(out: &mut String, vtk_type: &str, name: &str, comps: usize, bytes: &[u8]) {
    let _ = writeln!(
        out,
        "        <DataArray type=\"{vtk_type}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"binary\">\n{}\n        </DataArray>",
        encoded(bytes)
    );
}

fn le<T: Copy, const N: usize>(v: impl Iterator<Item = T>, to: impl Fn(T) -> [u8; N]) -> Vec<u8> {
    v.flat_map(to).collect()
}

/// Writes the particles of `subset` at simulated time `time` to `path`.
pub fn write_snapshot(
    path: &Path,
    p: &Particles,
    subset: Subset,
    time: f64,
    eos: &surfzone_engine::sph::eos::Tait,
    pos_double: bool,
) -> std::io::Result<()> {
    let idx: Vec<usize> = (0..p.len()).filter(|&i| subset.takes(p.kind[i])).collect();
    let n = idx.len();
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt32\">\n  <UnstructuredGrid>\n");
    s.push_str("    <FieldData>\n");
    array(&mut s, "Float64", "TimeValue", 1, &time.to_le_bytes());
    s.push_str("    </FieldData>\n");
    let _ = writeln!(s, "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    s.push_str("      <Points>\n");
    if pos_double {
        array(
            &mut s,
            "Float64",
            "Points",
            3,
            &le(idx.iter().flat_map(|&i| p.pos[i].to_array()), f64::to_le_bytes),
        );
    } else {
        array(
            &mut s,
            "Float32",
            "Points",
            3,
            &le(
                idx.iter().flat_map(|&i| p.pos[i].as_vec3().to_array()),
                f32::to_le_bytes,
            ),
        );
    }
    s.push_str("      </Points>\n      <Cells>\n");
    array(&mut s, "Int32", "connectivity", 1, &le(0..n as i32, i32::to_le_bytes));
    array(&mut s, "Int32", "offsets", 1, &le(1..=n as i32, i32::to_le_bytes));
    array(&mut s, "UInt8", "types", 1, &vec![1u8; n]);
    s.push_str("      </Cells>\n      <PointData Scalars=\"Rhop\" Vectors=\"Vel\">\n");
    array(
        &mut s,
        "UInt32",
        "Idp",
        1,
        &le(idx.iter().map(|&i| p.idp[i]), u32::to_le_bytes),
    );
    array(
        &mut s,
        "Float32",
        "Vel",
        3,
        &le(idx.iter().flat_map(|&i| p.vel[i].to_array()), f32::to_le_bytes),
    );
    array(
        &mut s,
        "Float32",
        "Rhop",
        1,
        &le(idx.iter().map(|&i| p.rho[i]), f32::to_le_bytes),
    );
    array(
        &mut s,
        "Float32",
        "Press",
        1,
        &le(idx.iter().map(|&i| eos.pressure(p.rho[i])), f32::to_le_bytes),
    );
    array(
        &mut s,
        "UInt16",
        "Mk",
        1,
        &le(idx.iter().map(|&i| p.mk[i]), u16::to_le_bytes),
    );
    array(
        &mut s,
        "UInt8",
        "Type",
        1,
        &idx.iter().map(|&i| p.kind[i].type_code()).collect::<Vec<u8>>(),
    );
    s.push_str("      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    f.write_all(s.as_bytes())?;
    f.flush()
}

/// Writes a ParaView collection listing `(time, relative file)` entries.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> std::io::Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, f) in entries {
        let _ = writeln!(s, "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{f}\"/>");
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    std::fs::write(path, s)
}
