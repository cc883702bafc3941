//! Advice for a user's own mesh, which cannot be re-tessellated: the edges and regions to refine,
//! from the attribution of the visible error of flat and Gouraud shading against Phong to the
//! mesh's edges (analyze-attribution; docs/model.md §4.10).
//!
//! The edges are those that together carry the attribution's share (80 % by default) of the
//! error given to edges, ranked by their error; a **region** is a connected set of them (edges
//! sharing a welded vertex), with its summed error, its share and its centre and radius in the
//! mesh's coordinates, ranked the same way: the places where splitting faces pays most.

pub use analyze_attribution::Config;
use analyze_attribution::{FeatureError, Input, analyze};
use anyhow::Result;
use glam::Vec3;
use serde::Serialize;
use shadelab_core::{RenderOptions, Scene};

/// An edge to refine.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RankedEdge {
    /// Rank, from 1.
    pub rank: usize,
    /// Its two welded vertex ids (indices of the mesh's vertices).
    pub vertices: [u32; 2],
    /// Its attributed FLIP error (sum over its pixels).
    pub error: f64,
    /// Its share of the error attributed to features.
    pub share: f64,
    /// Its pixels.
    pub pixels: usize,
    /// Its midpoint in the mesh's coordinates.
    pub midpoint: [f32; 3],
}

/// A connected group of the edges to refine.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Region {
    /// Rank, from 1.
    pub rank: usize,
    /// Its edges' ranks.
    pub edges: Vec<usize>,
    /// Its welded vertex ids, ascending.
    pub vertices: Vec<u32>,
    /// Summed error of its edges.
    pub error: f64,
    /// Its share of the error attributed to features.
    pub share: f64,
    /// Mean of its vertices' positions.
    pub centre: [f32; 3],
    /// Largest distance of a vertex from the centre.
    pub radius: f32,
}

/// What to refine for one shading model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Refine {
    /// "flat" or "gouraud".
    pub shading: &'static str,
    /// The attribution's summary sentence.
    pub summary: String,
    /// Edges of the mesh that carry error.
    pub edge_count: usize,
    /// The edges carrying the share, ranked.
    pub edges: Vec<RankedEdge>,
    /// Their connected regions, ranked.
    pub regions: Vec<Region>,
}

/// The advice for a mesh.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeshAdvice {
    /// The input's name.
    pub input: String,
    /// Image size of the attribution render.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The attribution's parameters.
    pub config: Config,
    /// Per shading model.
    pub shadings: Vec<Refine>,
    /// The attribution's warnings.
    pub warnings: Vec<String>,
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Group `edges` (ranked) into connected regions, with positions from `positions`.
fn regions(edges: &[RankedEdge], positions: &[Vec3]) -> Vec<Region> {
    let mut ids: Vec<u32> = edges.iter().flat_map(|e| e.vertices).collect();
    ids.sort_unstable();
    ids.dedup();
    let at = |v: u32| ids.binary_search(&v).expect("listed vertex");
    let mut parent: Vec<usize> = (0..ids.len()).collect();
    for e in edges {
        let (a, b) = (
            find(&mut parent, at(e.vertices[0])),
            find(&mut parent, at(e.vertices[1])),
        );
        parent[a.max(b)] = a.min(b);
    }
    let mut groups: std::collections::BTreeMap<usize, Vec<&RankedEdge>> = Default::default();
    for e in edges {
        let root = find(&mut parent, at(e.vertices[0]));
        groups.entry(root).or_default().push(e);
    }
    let mut out: Vec<Region> = groups
        .into_values()
        .map(|es| {
            let mut vs: Vec<u32> = es.iter().flat_map(|e| e.vertices).collect();
            vs.sort_unstable();
            vs.dedup();
            let pts: Vec<Vec3> = vs
                .iter()
                .filter_map(|&v| positions.get(v as usize).copied())
                .collect();
            let centre = pts.iter().copied().sum::<Vec3>() / pts.len().max(1) as f32;
            let radius = pts.iter().map(|p| p.distance(centre)).fold(0.0, f32::max);
            Region {
                rank: 0,
                edges: es.iter().map(|e| e.rank).collect(),
                vertices: vs,
                error: es.iter().map(|e| e.error).sum(),
                share: es.iter().map(|e| e.share).sum(),
                centre: centre.to_array(),
                radius,
            }
        })
        .collect();
    out.sort_by(|a, b| b.error.total_cmp(&a.error).then(a.edges.cmp(&b.edges)));
    for (i, r) in out.iter_mut().enumerate() {
        r.rank = i + 1;
    }
    out
}

/// The edges and regions of the one mesh of `scene` to refine, from the attribution of flat and
/// Gouraud against Phong of the same mesh under `options`' conventions.
pub fn advise_mesh(
    input: &str,
    scene: Scene,
    options: RenderOptions,
    cfg: &Config,
) -> Result<MeshAdvice> {
    anyhow::ensure!(
        scene.meshes.len() == 1,
        "{input}: the mesh advice takes one mesh, got {}",
        scene.meshes.len()
    );
    let positions = scene.meshes[0].positions.clone();
    let report = analyze(
        &Input {
            scene,
            options,
            reference: None,
        },
        cfg,
    )?;
    let shadings = report
        .shadings
        .iter()
        .map(|s| {
            let edges: Vec<RankedEdge> = s
                .edges
                .iter()
                .take(s.edges_for_share)
                .enumerate()
                .map(|(i, e): (usize, &FeatureError)| {
                    let p = |v: u32| positions.get(v as usize).copied().unwrap_or(Vec3::ZERO);
                    RankedEdge {
                        rank: i + 1,
                        vertices: e.vertices,
                        error: e.error,
                        share: e.share,
                        pixels: e.pixels,
                        midpoint: (0.5 * (p(e.vertices[0]) + p(e.vertices[1]))).to_array(),
                    }
                })
                .collect();
            Refine {
                shading: s.shading,
                summary: s.sentence(&report.config),
                edge_count: s.edge_count,
                regions: regions(&edges, &positions),
                edges,
            }
        })
        .collect();
    Ok(MeshAdvice {
        input: input.to_owned(),
        width: report.width,
        height: report.height,
        config: report.config,
        shadings,
        warnings: report.warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(rank: usize, a: u32, b: u32, error: f64) -> RankedEdge {
        RankedEdge {
            rank,
            vertices: [a, b],
            error,
            share: error / 10.0,
            pixels: 1,
            midpoint: [0.0; 3],
        }
    }

    #[test]
    fn regions_join_edges_through_shared_vertices_and_rank_by_error() {
        let positions: Vec<Vec3> = (0..8).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect();
        let es = vec![
            edge(1, 5, 6, 3.0),
            edge(2, 0, 1, 2.0),
            edge(3, 1, 2, 2.0),
            edge(4, 6, 7, 0.5),
        ];
        let r = regions(&es, &positions);
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].edges, vec![2, 3]);
        assert_eq!(r[0].vertices, vec![0, 1, 2]);
        assert!((r[0].error - 4.0).abs() < 1e-12);
        assert_eq!(r[0].centre, [1.0, 0.0, 0.0]);
        assert_eq!(r[0].radius, 1.0);
        assert_eq!(r[1].edges, vec![1, 4]);
        assert_eq!(r[1].rank, 2);
    }
}
