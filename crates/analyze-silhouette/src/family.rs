//! Generator families whose outline is a polygon of N sides: the sweep over N rebuilds the
//! input's generator with another N, keeping its other parameters in proportion.
//! Invariant: [`Family::build`] with the N parsed from a name rebuilds that same mesh.

use shadelab_core::Mesh;
use shadelab_mesh::generate;

/// A generator family, parameterised by its number of segments around the axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Family {
    /// `uv-sphere-NxR`: R rings per N segments kept in proportion, rounded to an even count so
    /// the equator is a ring of vertices (the outline seen along the axis).
    UvSphere {
        /// rings / segments of the input.
        ring_ratio: f64,
    },
    /// `cylinder-N` or `cylinder-N-capped`.
    Cylinder {
        /// with end caps
        capped: bool,
    },
    /// `cone-N` or `cone-N-capped`.
    Cone {
        /// with the base cap
        capped: bool,
    },
    /// `torus-NxR`: tube segments R kept in proportion (at least 3).
    Torus {
        /// tube segments / major segments of the input.
        ring_ratio: f64,
    },
}

impl Family {
    /// The family and N of a canonical generator name, if it is one of the families.
    pub fn parse(name: &str) -> Option<(Self, u32)> {
        let pair = |s: &str| -> Option<(u32, u32)> {
            let (a, b) = s.split_once('x')?;
            Some((a.parse().ok()?, b.parse().ok()?))
        };
        if let Some(rest) = name.strip_prefix("uv-sphere-") {
            let (s, r) = pair(rest)?;
            return Some((
                Self::UvSphere {
                    ring_ratio: r as f64 / s as f64,
                },
                s,
            ));
        }
        if let Some(rest) = name.strip_prefix("torus-") {
            let (s, r) = pair(rest)?;
            return Some((
                Self::Torus {
                    ring_ratio: r as f64 / s as f64,
                },
                s,
            ));
        }
        for (prefix, cyl) in [("cylinder-", true), ("cone-", false)] {
            if let Some(rest) = name.strip_prefix(prefix) {
                let (n, capped) = match rest.strip_suffix("-capped") {
                    Some(n) => (n, true),
                    None => (rest, false),
                };
                let n = n.parse().ok()?;
                let f = if cyl {
                    Self::Cylinder { capped }
                } else {
                    Self::Cone { capped }
                };
                return Some((f, n));
            }
        }
        None
    }

    /// The generator name of the member with `n` segments.
    pub fn name(&self, n: u32) -> String {
        match *self {
            Self::UvSphere { ring_ratio } => {
                let r = (2.0 * (n as f64 * ring_ratio / 2.0).round()).max(2.0) as u32;
                format!("uv-sphere-{n}x{r}")
            }
            Self::Torus { ring_ratio } => {
                let r = (n as f64 * ring_ratio).round().max(3.0) as u32;
                format!("torus-{n}x{r}")
            }
            Self::Cylinder { capped } => {
                format!("cylinder-{n}{}", if capped { "-capped" } else { "" })
            }
            Self::Cone { capped } => format!("cone-{n}{}", if capped { "-capped" } else { "" }),
        }
    }

    /// The member with `n` segments.
    pub fn build(&self, n: u32) -> Result<Mesh, String> {
        generate::generate(&self.name(n))
            .map(|g| g.mesh)
            .map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for name in [
            "uv-sphere-32x16",
            "torus-32x8",
            "cylinder-16-capped",
            "cone-12",
        ] {
            let (f, n) = Family::parse(name).unwrap();
            assert_eq!(f.name(n), name);
        }
        assert_eq!(Family::parse("cube"), None);
        let (f, _) = Family::parse("uv-sphere-32x16").unwrap();
        assert_eq!(f.name(45), "uv-sphere-45x22");
    }
}
