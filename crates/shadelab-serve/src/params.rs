//! A request's query string, validated into [`Settings`] with the CLI's limits. Every value is
//! checked before any work; a bad one is a [`BadRequest`] naming the parameter and what was
//! expected (the server answers it with status 400). No value is ever used as a path: a mesh is a
//! generator name (checked by the generator) or the index of a file named on the command line.

use shadelab_core::{Interpolation, PolygonMode, Shading, Specular};

/// Longest accepted value of one parameter, in bytes (generator names and numbers are far
/// shorter).
pub const MAX_VALUE_LEN: usize = 64;
/// Most parameters in one query.
pub const MAX_PARAMS: usize = 32;
/// Largest specular exponent accepted (the model is defined for any n ≥ 0; beyond this the
/// highlight is narrower than a pixel at any size the page shows).
pub const MAX_SHININESS: f32 = 10_000.0;
/// Largest rotation in degrees (the page wraps its angle; this only keeps `angle_deg` small).
pub const MAX_ROTATION_DEG: f32 = 3600.0;
/// Largest viewing distance in pixels per degree (a 4K screen seen from 10 m is ~600).
pub const MAX_PPD: f64 = 1000.0;

/// A request the server refuses with status 400, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadRequest(pub String);

impl std::fmt::Display for BadRequest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadRequest {}

fn bad(msg: impl Into<String>) -> BadRequest {
    BadRequest(msg.into())
}

/// Which mesh a view shows.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshChoice {
    /// A generator name (`uv-sphere-64x32`), checked by `shadelab_mesh::generate`.
    Generator(String),
    /// The k-th file named on the command line.
    File(usize),
}

/// Everything the page controls: one view.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The mesh.
    pub mesh: MeshChoice,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Shading model.
    pub shading: Shading,
    /// Interpolation of the shading across primitives.
    pub interpolation: Interpolation,
    /// Polygons as fans of triangles or whole scanline polygons.
    pub polygons: PolygonMode,
    /// Specular model.
    pub specular: Specular,
    /// Specular exponent n of the material.
    pub shininess: f32,
    /// Direction toward the directional light (not normalised; not zero).
    pub light: [f32; 3],
    /// Rotation of the object about the vertical axis through its centre, degrees.
    pub rotation_deg: f32,
    /// Perspective field of view in degrees, or `None` for the orthographic view.
    pub fovy_deg: Option<f32>,
    /// Viewing distance in pixels per degree (the Mach-band perception model).
    pub ppd: f64,
    /// The image row of the luminance profile, or `None` for the analyzer's choice.
    pub row: Option<u32>,
    /// Only the silhouette measure (the sweep's points), no image.
    pub silhouette_only: bool,
    /// Also the stripes overlay: an object-space attribute interpolated like the shading.
    pub stripes: bool,
}

impl Settings {
    /// The page's first view: a 640×480 perspective view of a 64×32 UV sphere under Gouraud
    /// shading, lit from the upper left.
    pub fn initial() -> Self {
        Self {
            mesh: MeshChoice::Generator("uv-sphere-64x32".into()),
            width: 640,
            height: 480,
            shading: Shading::Gouraud,
            interpolation: Interpolation::Perspective,
            polygons: PolygonMode::Triangulate,
            specular: Specular::Phong,
            shininess: 32.0,
            light: [-0.4, 0.5, 0.768],
            rotation_deg: 0.0,
            fovy_deg: Some(40.0),
            ppd: analyze_mach_bands::Config::DEFAULT.ppd,
            row: None,
            silhouette_only: false,
            stripes: false,
        }
    }

    /// Parse a query string (`a=1&b=2`, no leading `?`); absent parameters keep
    /// [`Settings::initial`]'s values.
    pub fn from_query(query: &str) -> Result<Self, BadRequest> {
        let mut s = Self::initial();
        let mut seen: Vec<&str> = Vec::new();
        let pairs: Vec<&str> = query.split('&').filter(|p| !p.is_empty()).collect();
        if pairs.len() > MAX_PARAMS {
            return Err(bad(format!(
                "{} parameters; at most {MAX_PARAMS}",
                pairs.len()
            )));
        }
        for pair in pairs {
            let (key, value) = pair.split_once('=').ok_or_else(|| {
                bad(format!(
                    "parameter {:?} has no value (key=value)",
                    clip(pair)
                ))
            })?;
            if value.len() > MAX_VALUE_LEN {
                return Err(bad(format!(
                    "parameter `{}`: value of {} bytes; at most {MAX_VALUE_LEN}",
                    clip(key),
                    value.len()
                )));
            }
            if let Some(c) = value
                .chars()
                .find(|c| !(c.is_ascii_alphanumeric() || "._-+,".contains(*c)))
            {
                return Err(bad(format!(
                    "parameter `{}`: character {c:?} not allowed (letters, digits and . _ - + , only)",
                    clip(key)
                )));
            }
            if seen.contains(&key) {
                return Err(bad(format!("parameter `{}` given twice", clip(key))));
            }
            seen.push(key);
            s.set(key, value)?;
        }
        let max_side = shadelab_core::raster::MAX_DIMENSION;
        let pixels = s.width as u64 * s.height as u64;
        if pixels > shadelab_core::render::DEFAULT_MAX_PIXELS {
            return Err(bad(format!(
                "image {}×{} = {pixels} pixels exceeds the limit of {} (the CLI's --max-pixels \
                 default; at most {max_side} per side)",
                s.width,
                s.height,
                shadelab_core::render::DEFAULT_MAX_PIXELS
            )));
        }
        if let Some(r) = s.row
            && r >= s.height
        {
            return Err(bad(format!(
                "parameter `row`: {r} is outside the image (height {})",
                s.height
            )));
        }
        Ok(s)
    }

    fn set(&mut self, key: &str, v: &str) -> Result<(), BadRequest> {
        let max_side = shadelab_core::raster::MAX_DIMENSION;
        match key {
            "mesh" => {
                self.mesh = match v.strip_prefix("file") {
                    Some(k) if !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()) => {
                        MeshChoice::File(k.parse().map_err(|_| {
                            bad(format!(
                                "parameter `mesh`: no file {v:?} on the command line"
                            ))
                        })?)
                    }
                    _ => MeshChoice::Generator(v.to_string()),
                }
            }
            "w" | "h" => {
                let n: u32 = v
                    .parse()
                    .ok()
                    .filter(|&n| n >= 1 && n <= max_side)
                    .ok_or_else(|| {
                        bad(format!(
                            "parameter `{key}`: expected 1 to {max_side} pixels, got {v:?}"
                        ))
                    })?;
                if key == "w" {
                    self.width = n;
                } else {
                    self.height = n;
                }
            }
            "shading" => {
                self.shading = shadelab_scene::parse_shading(v).ok_or_else(|| {
                    bad(format!(
                        "parameter `shading`: expected flat, gouraud or phong, got {v:?}"
                    ))
                })?
            }
            "interp" => {
                self.interpolation = shadelab_scene::parse_interpolation(v).ok_or_else(|| {
                    bad(format!(
                        "parameter `interp`: expected perspective or affine, got {v:?}"
                    ))
                })?
            }
            "polygons" => {
                self.polygons = match v {
                    "triangulate" => PolygonMode::Triangulate,
                    "scanline" => PolygonMode::Scanline,
                    _ => {
                        return Err(bad(format!(
                            "parameter `polygons`: expected triangulate or scanline, got {v:?}"
                        )));
                    }
                }
            }
            "specular" => {
                self.specular = match v {
                    "phong" => Specular::Phong,
                    "blinn-phong" => Specular::BlinnPhong,
                    _ => {
                        return Err(bad(format!(
                            "parameter `specular`: expected phong or blinn-phong, got {v:?}"
                        )));
                    }
                }
            }
            "n" => {
                self.shininess = number(key, v)?;
                if !(0.0..=MAX_SHININESS).contains(&self.shininess) {
                    return Err(bad(format!(
                        "parameter `n`: the specular exponent must be in [0, {MAX_SHININESS}], got {v}"
                    )));
                }
            }
            "light" => {
                let parts: Vec<&str> = v.split(',').collect();
                let [x, y, z] = parts.as_slice() else {
                    return Err(bad(format!(
                        "parameter `light`: expected X,Y,Z (three numbers), got {v:?}"
                    )));
                };
                let l = [number(key, x)?, number(key, y)?, number(key, z)?];
                let len2: f64 = l.iter().map(|&c| c as f64 * c as f64).sum();
                if !(len2 > 1e-12 && len2 < 1e12) {
                    return Err(bad(format!(
                        "parameter `light`: the direction {v} is zero or too long"
                    )));
                }
                self.light = l;
            }
            "rot" => {
                self.rotation_deg = number(key, v)?;
                if self.rotation_deg.abs() > MAX_ROTATION_DEG {
                    return Err(bad(format!(
                        "parameter `rot`: expected degrees in [-{MAX_ROTATION_DEG}, {MAX_ROTATION_DEG}], got {v}"
                    )));
                }
            }
            "fov" => {
                let f: f32 = number(key, v)?;
                self.fovy_deg = if f == 0.0 {
                    None
                } else if f > 0.0 && f < 180.0 {
                    Some(f)
                } else {
                    return Err(bad(format!(
                        "parameter `fov`: expected 0 (orthographic) or degrees in (0, 180), got {v}"
                    )));
                };
            }
            "ppd" => {
                let p: f64 = v
                    .parse()
                    .ok()
                    .filter(|p: &f64| p.is_finite() && *p > 0.0 && *p <= MAX_PPD)
                    .ok_or_else(|| {
                        bad(format!(
                            "parameter `ppd`: expected pixels per degree in (0, {MAX_PPD}], got {v:?}"
                        ))
                    })?;
                self.ppd = p;
            }
            "row" => {
                self.row = if v == "auto" {
                    None
                } else {
                    Some(v.parse().map_err(|_| {
                        bad(format!(
                            "parameter `row`: expected a row index or auto, got {v:?}"
                        ))
                    })?)
                }
            }
            "only" => {
                self.silhouette_only = match v {
                    "silhouette" => true,
                    "all" => false,
                    _ => {
                        return Err(bad(format!(
                            "parameter `only`: expected silhouette or all, got {v:?}"
                        )));
                    }
                }
            }
            "stripes" => {
                self.stripes = match v {
                    "1" => true,
                    "0" => false,
                    _ => {
                        return Err(bad(format!(
                            "parameter `stripes`: expected 0 or 1, got {v:?}"
                        )));
                    }
                }
            }
            // A cache-busting counter the page may add; ignored.
            "t" => {}
            _ => return Err(bad(format!("unknown parameter `{}`", clip(key)))),
        }
        Ok(())
    }

    /// The query string that gives these settings back through [`Settings::from_query`].
    pub fn to_query(&self) -> String {
        let mesh = match &self.mesh {
            MeshChoice::Generator(g) => g.clone(),
            MeshChoice::File(k) => format!("file{k}"),
        };
        let [x, y, z] = self.light;
        format!(
            "mesh={mesh}&w={}&h={}&shading={}&interp={}&polygons={}&specular={}&n={}&light={x},{y},{z}&rot={}&fov={}&ppd={}&row={}&stripes={}",
            self.width,
            self.height,
            crate::view::shading_name(self.shading),
            interpolation_name(self.interpolation),
            polygons_name(self.polygons),
            specular_name(self.specular),
            self.shininess,
            self.rotation_deg,
            self.fovy_deg.unwrap_or(0.0),
            self.ppd,
            self.row.map_or("auto".to_string(), |r| r.to_string()),
            u8::from(self.stripes)
        )
    }
}

/// The scene-file word for an interpolation.
pub fn interpolation_name(i: Interpolation) -> &'static str {
    match i {
        Interpolation::Perspective => "perspective",
        Interpolation::Affine => "affine",
    }
}

/// The scene-file word for a polygon mode.
pub fn polygons_name(p: PolygonMode) -> &'static str {
    match p {
        PolygonMode::Triangulate => "triangulate",
        PolygonMode::Scanline => "scanline",
    }
}

/// The scene-file word for a specular model.
pub fn specular_name(s: Specular) -> &'static str {
    match s {
        Specular::Phong => "phong",
        Specular::BlinnPhong => "blinn-phong",
    }
}

fn number(key: &str, v: &str) -> Result<f32, BadRequest> {
    v.parse::<f32>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| bad(format!("parameter `{key}`: {v:?} is not a finite number")))
}

/// At most 40 characters of a request's text, for an error message.
fn clip(s: &str) -> String {
    s.chars().take(40).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_query_round_trips_and_bad_values_name_the_parameter() {
        let mut s = Settings::initial();
        s.shading = Shading::Phong;
        s.rotation_deg = 12.5;
        s.row = Some(100);
        s.fovy_deg = None;
        s.mesh = MeshChoice::File(1);
        s.stripes = true;
        assert_eq!(Settings::from_query(&s.to_query()), Ok(s));
        assert_eq!(Settings::from_query(""), Ok(Settings::initial()));
        for (q, word) in [
            ("w=0", "`w`"),
            ("w=99999999999", "`w`"),
            ("w=16384&h=16384", "exceeds"),
            ("shading=toon", "`shading`"),
            ("n=-1", "`n`"),
            ("n=inf", "`n`"),
            ("light=0,0,0", "`light`"),
            ("light=1,2", "`light`"),
            ("rot=1e9", "`rot`"),
            ("fov=180", "`fov`"),
            ("ppd=0", "`ppd`"),
            ("row=480", "`row`"),
            ("stripes=yes", "`stripes`"),
            ("mesh=../../etc/passwd", "not allowed"),
            ("mesh=%2e%2e", "not allowed"),
            ("bogus=1", "unknown parameter"),
            ("w=1&w=2", "twice"),
            ("w", "no value"),
        ] {
            let e = Settings::from_query(q).expect_err(q).0;
            assert!(e.contains(word), "{q}: {e}");
        }
        let long = format!("mesh={}", "a".repeat(MAX_VALUE_LEN + 1));
        assert!(Settings::from_query(&long).is_err());
        let many = vec!["t=1"; MAX_PARAMS + 1].join("&");
        assert!(Settings::from_query(&many).is_err());
    }
}
