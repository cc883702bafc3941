//! `shadelab mesh-info MESH.obj [--json]`: counts (vertices, faces, triangles, zero-area faces,
//! boundary and non-manifold edges after welding, duplicate vertices, T-junctions) and bounds.

use anyhow::Result;
use serde_json::json;
use shadelab_mesh::obj::{NormalsSource, load_obj};
use shadelab_mesh::topology::{TopologyOptions, topology};
use std::path::PathBuf;
use std::process::ExitCode;

/// T-junctions listed one by one (text and JSON); the count is always complete.
const MAX_LISTED_T_JUNCTIONS: usize = 1000;

/// Arguments of `shadelab mesh-info`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The mesh (OBJ).
    pub mesh: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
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
    let loaded = load_obj(&a.mesh)?;
    let m = &loaded.mesh;
    let opts = TopologyOptions {
        weld_rel_tol: a.weld_tol,
        t_junction_rel_tol: a.t_junction_tol,
        ..TopologyOptions::default()
    };
    let r = topology(m, &opts);
    let (lo, hi) = m.bounds().expect("a loaded mesh has vertices");
    let normals = match loaded.normals {
        NormalsSource::FromFile => "from the file",
        NormalsSource::Partial { .. } => "from the file, computed where missing (area-weighted)",
        NormalsSource::ComputedAreaWeighted => "computed (area-weighted)",
    };
    let listed = &r.t_junctions[..r.t_junctions.len().min(MAX_LISTED_T_JUNCTIONS)];
    if a.json {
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
            "file": a.mesh.display().to_string(),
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
            "t_junction_indices": "0-based vertex indices of the loaded mesh (tobj numbers vertices by first use in the faces, not by v record)",
            "bounds": { "min": lo.to_array(), "max": hi.to_array() },
            "normals": normals,
            "weld_rel_tol": a.weld_tol,
            "t_junction_rel_tol": a.t_junction_tol,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("{}", a.mesh.display());
        println!("  vertices            {}", r.vertices);
        println!("  faces               {}", r.faces);
        println!("  triangles           {}", r.triangles);
        println!("  zero-area faces     {}", r.zero_area_faces);
        println!("  edges (welded)      {}", r.edges);
        println!("  boundary edges      {}", r.boundary_edges);
        println!("  non-manifold edges  {}", r.non_manifold_edges);
        println!("  winding conflicts   {}", r.inconsistent_winding_edges);
        println!("  duplicate vertices  {}", r.duplicate_vertices);
        println!("  collapsed faces     {}", r.collapsed_faces);
        println!("  T-junctions         {}", r.t_junctions.len());
        println!("  bounds              {lo} .. {hi}");
        println!("  normals             {normals}");
        if !listed.is_empty() {
            println!(
                "  (vertex indices: 0-based, in load order: tobj numbers vertices by first use)"
            );
        }
        for t in listed {
            println!(
                "    T-vertex {} on edge ({}, {}) at t = {} {}",
                t.vertex, t.edge.0, t.edge.1, t.t, t.position
            );
        }
        if listed.len() < r.t_junctions.len() {
            println!("    ... {} more", r.t_junctions.len() - listed.len());
        }
    }
    Ok(ExitCode::SUCCESS)
}
