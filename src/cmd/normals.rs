//! `shadelab normals MESH.obj --weighting W [--crease-deg A] -o OUT.obj`: recompute a mesh's
//! vertex normals (uniform, area, angle or Max weights; optional crease splitting) and write it.

use super::choice::WeightingArg;
use anyhow::{Result, bail};
use shadelab_mesh::normals::{Weighting, vertex_normals, with_crease};
use shadelab_mesh::obj::{load_obj, obj_to_string};
use shadelab_report::output::{guard_inputs, write_atomic};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `shadelab normals`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The mesh (OBJ).
    pub mesh: PathBuf,
    /// Weighting of face normals.
    #[arg(long, value_enum)]
    pub weighting: WeightingArg,
    /// Split vertices where faces meet at more than this angle (degrees, 0..=180).
    #[arg(long)]
    pub crease_deg: Option<f64>,
    /// Output OBJ (`-` for standard output).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Allow the output to overwrite the input.
    #[arg(long)]
    pub force: bool,
}

/// Run `shadelab normals`.
pub fn run(a: Args) -> Result<ExitCode> {
    let w: Weighting = a.weighting.into();
    if let Some(c) = a.crease_deg
        && !(c.is_finite() && (0.0..=180.0).contains(&c))
    {
        bail!("--crease-deg: expected an angle in degrees within 0..=180, got {c}");
    }
    super::io::plan_outputs(&[("-o", &a.output)])?;
    guard_inputs(&a.output, &[&a.mesh], a.force)?;
    let loaded = load_obj(&a.mesh)?;
    let input_vertices = loaded.mesh.positions.len();
    let (mesh, result) = match a.crease_deg {
        Some(c) => with_crease(&loaded.mesh, w, c.to_radians()),
        None => {
            let r = vertex_normals(&loaded.mesh, w);
            let mut m = loaded.mesh;
            m.normals = r.normals.clone();
            (m, r)
        }
    };
    write_atomic(&a.output, obj_to_string(&mesh).as_bytes())?;
    note!(
        "{}: {} vertices ({} in the input), {} faces, {} weighting; {} zero-area face(s) excluded, {} vertex(es) with the fallback normal",
        a.output.display(),
        mesh.positions.len(),
        input_vertices,
        mesh.face_count(),
        w.name(),
        result.zero_area_faces,
        result.fallback_vertices
    );
    Ok(ExitCode::SUCCESS)
}
