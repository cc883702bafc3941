//! `shadelab mesh-info MESH.obj|DIR… [--json PATH]`: counts (vertices, faces, triangles,
//! zero-area faces, boundary and non-manifold edges after welding, duplicate vertices,
//! T-junctions) and bounds, for one mesh or a library of them in parallel.

use super::batch::{self, Shard};
use super::io::{ERROR, JsonOut, SUCCESS};
use anyhow::{Context, Result};
use serde_json::json;
use shadelab_mesh::ids::FileIds;
use shadelab_mesh::obj::{NormalsSource, load_obj};
use shadelab_mesh::topology::{TopologyOptions, topology};
use shadelab_report::file_ids::{self, At, Id, Json, MeshOf, MeshOrigin, Origins, Rule};
use std::fmt::Write as _;
use std::path::Path;
use std::path::PathBuf;
use std::process::ExitCode;

/// T-junctions listed one by one (text and JSON); the count is always complete.
const MAX_LISTED_T_JUNCTIONS: usize = 1000;

/// The T-junction list's ids: each T-vertex and the two ends of the edge it lies on, as the
/// file's `v` records (`KEY_in_file`), the way the analyzers' reports carry them.
const MESH_INFO: &[Rule] = &[Rule {
    at: "t_junction_list[]",
    mesh: MeshOf::First,
    ids: &[("vertex", Id::Vertex), ("edge", Id::Vertex)],
}];

/// Arguments of `shadelab mesh-info`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Meshes (OBJ) and folders (every `*.obj` below, recursively); `-` reads standard input.
    #[arg(required = true, value_name = "MESH.obj|DIR")]
    pub meshes: Vec<PathBuf>,
    /// Write the counts as JSON to this file (`-`: standard output, and the text is not printed):
    /// one object for one mesh, one object per line (JSON lines) for several.
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
    /// Take the I-th of N shares (1-based) of the sorted file list (see the README's batch use).
    #[arg(long, value_name = "I/N", value_parser = batch::parse_shard)]
    pub shard: Option<Shard>,
    /// Worker threads over the files (default: every core; the output is the same for any count).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Weld tolerance relative to the bounding-box diagonal (positions closer are one vertex).
    #[arg(long, default_value_t = shadelab_mesh::normals::DEFAULT_WELD_REL_TOL)]
    pub weld_tol: f32,
    /// T-junction tolerance relative to the edge length.
    #[arg(long, default_value_t = shadelab_mesh::topology::DEFAULT_T_JUNCTION_REL_TOL)]
    pub t_junction_tol: f32,
}

/// Run `shadelab mesh-info`.
pub fn run(a: Args) -> Result<ExitCode> {
    for (flag, v) in [
        ("--weld-tol", a.weld_tol),
        ("--t-junction-tol", a.t_junction_tol),
    ] {
        if !(v.is_finite() && (0.0..1.0).contains(&v)) {
            anyhow::bail!("{flag}: expected a relative tolerance in [0, 1), got {v}");
        }
    }
    let threads = batch::threads(a.threads)?;
    let files = batch::collect_files(&a.meshes, a.shard)?;
    if let Some(j) = &a.json {
        super::io::plan_outputs(&[("--json", j)])?;
        let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
        shadelab_report::output::guard_inputs(j, &inputs, false)?;
    }
    let mut json = JsonOut::new(
        a.json.as_deref(),
        batch::json_inputs(&a.meshes, a.shard, files.len()),
    );
    let results = batch::run(&files, threads, "mesh-info", |f| info(&a, f))?;
    let mut status = SUCCESS;
    let mut unreadable = 0;
    for (f, r) in files.iter().zip(results) {
        match r {
            Ok((text, v)) => {
                if !json.to_stdout() {
                    out!("{text}");
                }
                json.emit(&v)?;
            }
            // One file that cannot be read is an error of the run; the others are still reported.
            Err(e) if files.len() > 1 => {
                eprintln!("error: {}: {e:#}", f.display());
                json.emit(&json!({ "file": f.display().to_string(), "error": format!("{e:#}") }))?;
                status = ERROR;
                unreadable += 1;
            }
            Err(e) => return Err(e),
        }
    }
    json.finish()?;
    if files.len() > 1 {
        note!(
            "summary: {} meshes, {} read, {} unreadable",
            files.len(),
            files.len() - unreadable,
            unreadable
        );
    }
    Ok(ExitCode::from(status))
}

/// One mesh's text block and JSON object.
fn info(a: &Args, path: &Path) -> Result<(String, Json)> {
    let loaded = load_obj(path)?;
    let m = &loaded.mesh;
    let opts = TopologyOptions {
        weld_rel_tol: a.weld_tol,
        t_junction_rel_tol: a.t_junction_tol,
        ..TopologyOptions::default()
    };
    let r = topology(m, &opts);
    let (lo, hi) = m
        .bounds()
        .with_context(|| format!("{}: the mesh has no vertices", path.display()))?;
    let normals = match loaded.normals {
        NormalsSource::FromFile => "from the file",
        NormalsSource::Partial { .. } => "from the file, computed where missing (area-weighted)",
        NormalsSource::ComputedAreaWeighted => "computed (area-weighted)",
    };
    let listed = &r.t_junctions[..r.t_junctions.len().min(MAX_LISTED_T_JUNCTIONS)];
    let origins = Origins::single(
        MeshOrigin::File {
            path: path.display().to_string(),
            ids: FileIds::of_obj(&loaded),
        },
        false,
    );
    let name = |v: u32| origins.vertex_name(At::First, v);
    let tj: Vec<_> = listed
        .iter()
        .map(|t| {
            json!({
                "vertex": t.vertex,
                "edge": [t.edge.0, t.edge.1],
                "t": t.t,
                "position": t.position.to_array(),
            })
        })
        .collect();
    let v = json!({
        "file": path.display().to_string(),
        "vertices": r.vertices,
        "faces": r.faces,
        "triangles": r.triangles,
        "zero_area_faces": r.zero_area_faces,
        "edges": r.edges,
        "boundary_edges": r.boundary_edges,
        "non_manifold_edges": r.non_manifold_edges,
        "inconsistent_winding_edges": r.inconsistent_winding_edges,
        "duplicate_vertices": r.duplicate_vertices,
        "collapsed_faces": r.collapsed_faces,
        "t_junctions": r.t_junctions.len(),
        "t_junction_list": tj,
        "t_junction_list_truncated": listed.len() < r.t_junctions.len(),
        "t_junction_indices": "vertex and edge: 0-based indices of the loaded mesh; vertex_in_file and edge_in_file: the file's 1-based v records and their lines",
        "bounds": { "min": lo.to_array(), "max": hi.to_array() },
        "normals": normals,
        "weld_rel_tol": a.weld_tol,
        "t_junction_rel_tol": a.t_junction_tol,
    });
    let mut v = Json::of(&v)?;
    file_ids::annotate(&mut v, MESH_INFO, &origins);
    let mut text = String::new();
    macro_rules! w {
        ($($t:tt)*) => {{ let _ = writeln!(text, $($t)*); }};
    }
    w!("{}", path.display());
    w!("  vertices            {}", r.vertices);
    w!("  faces               {}", r.faces);
    w!("  triangles           {}", r.triangles);
    w!("  zero-area faces     {}", r.zero_area_faces);
    w!("  edges (welded)      {}", r.edges);
    w!("  boundary edges      {}", r.boundary_edges);
    w!("  non-manifold edges  {}", r.non_manifold_edges);
    w!("  winding conflicts   {}", r.inconsistent_winding_edges);
    w!("  duplicate vertices  {}", r.duplicate_vertices);
    w!("  collapsed faces     {}", r.collapsed_faces);
    w!("  T-junctions         {}", r.t_junctions.len());
    w!("  bounds              {lo} .. {hi}");
    w!("  normals             {normals}");
    for t in listed {
        w!(
            "    T-vertex {} on edge {} at t = {} {}",
            name(t.vertex),
            origins.edge_name(At::First, [t.edge.0, t.edge.1]),
            t.t,
            t.position
        );
    }
    if listed.len() < r.t_junctions.len() {
        w!("    ... {} more", r.t_junctions.len() - listed.len());
    }
    Ok((text, v))
}
