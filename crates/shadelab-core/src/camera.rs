//! Look-at camera with OpenGL perspective (vertical fovy) or orthographic projection.
//! Invariant: a constructed [`Camera`] has a non-degenerate view basis and valid clip planes.

use glam::{Mat4, Vec3, Vec4};
use thiserror::Error;

/// The projection of a camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// `gluPerspective`: vertical field of view in radians.
    Perspective {
        /// Vertical field of view, radians, in (0, π).
        fovy: f32,
    },
    /// `glOrtho` symmetric about the view axis; `height` is the world-space view height.
    Orthographic {
        /// World-space height of the view volume.
        height: f32,
    },
}

/// Why a camera is invalid.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum CameraError {
    /// eye and target coincide.
    #[error(
        "camera eye equals target: the view direction is undefined; move the eye or the target"
    )]
    EyeEqualsTarget,
    /// up is zero or parallel to the view direction.
    #[error(
        "camera up vector is zero or parallel to the view direction; choose an up not along target − eye"
    )]
    DegenerateUp,
    /// A number is not finite.
    #[error("camera {0} must be finite")]
    NonFinite(&'static str),
    /// Bad clip planes.
    #[error(
        "camera needs 0 < near < far for perspective (near < far for orthographic), got near = {near}, far = {far}"
    )]
    ClipPlanes {
        /// near plane
        near: f32,
        /// far plane
        far: f32,
    },
    /// Bad field of view or ortho height.
    #[error("camera {0}")]
    BadProjection(String),
}

/// A look-at camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position (world).
    pub eye: Vec3,
    /// Point looked at (world).
    pub target: Vec3,
    /// Up hint (world).
    pub up: Vec3,
    /// Projection.
    pub projection: Projection,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
}

impl Camera {
    /// A validated camera.
    pub fn new(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        projection: Projection,
        near: f32,
        far: f32,
    ) -> Result<Self, CameraError> {
        for (name, v) in [("eye", eye), ("target", target), ("up", up)] {
            if !v.is_finite() {
                return Err(CameraError::NonFinite(name));
            }
        }
        if !near.is_finite() || !far.is_finite() {
            return Err(CameraError::NonFinite("near/far"));
        }
        let dir = target - eye;
        if dir.length_squared() <= 1e-20 * (eye.length_squared() + target.length_squared() + 1e-30)
        {
            return Err(CameraError::EyeEqualsTarget);
        }
        let f = dir.normalize();
        let side = f.cross(up);
        if up.length_squared() == 0.0 || side.length_squared() <= 1e-12 * up.length_squared() {
            return Err(CameraError::DegenerateUp);
        }
        match projection {
            Projection::Perspective { fovy } => {
                if !(fovy.is_finite() && fovy > 0.0 && fovy < std::f32::consts::PI) {
                    return Err(CameraError::BadProjection(format!(
                        "fovy must be in (0°, 180°), got {}°",
                        fovy.to_degrees()
                    )));
                }
                if !(near > 0.0 && far > near) {
                    return Err(CameraError::ClipPlanes { near, far });
                }
            }
            Projection::Orthographic { height } => {
                if !(height.is_finite() && height > 0.0) {
                    return Err(CameraError::BadProjection(format!(
                        "ortho_height must be positive, got {height}"
                    )));
                }
                if far <= near {
                    return Err(CameraError::ClipPlanes { near, far });
                }
            }
        }
        Ok(Self {
            eye,
            target,
            up,
            projection,
            near,
            far,
        })
    }

    /// Unit view direction (eye toward target).
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye).normalize()
    }

    /// `gluLookAt` view matrix (world → eye space, the eye looks down −z).
    pub fn view_from_world(&self) -> Mat4 {
        // gluLookAt: rows s, u, −f with s = normalize(f × up), u = s × f.
        let f = self.forward();
        let s = f.cross(self.up).normalize();
        let u = s.cross(f);
        Mat4::from_cols(
            Vec4::new(s.x, u.x, -f.x, 0.0),
            Vec4::new(s.y, u.y, -f.y, 0.0),
            Vec4::new(s.z, u.z, -f.z, 0.0),
            Vec4::new(-s.dot(self.eye), -u.dot(self.eye), f.dot(self.eye), 1.0),
        )
    }

    /// OpenGL projection matrix (eye → clip space, z in [−w, w]) for `aspect` = width / height.
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        match self.projection {
            Projection::Perspective { fovy } => {
                // gluPerspective.
                // libm's tanf: the same bits on every CPU (the C library's may differ).
                let f = 1.0 / libm::tanf(0.5 * fovy);
                let (n, fa) = (self.near, self.far);
                Mat4::from_cols(
                    Vec4::new(f / aspect, 0.0, 0.0, 0.0),
                    Vec4::new(0.0, f, 0.0, 0.0),
                    Vec4::new(0.0, 0.0, (fa + n) / (n - fa), -1.0),
                    Vec4::new(0.0, 0.0, 2.0 * fa * n / (n - fa), 0.0),
                )
            }
            Projection::Orthographic { height } => {
                // glOrtho(−w, w, −h, h, near, far).
                let h = 0.5 * height;
                let w = h * aspect;
                let (n, fa) = (self.near, self.far);
                Mat4::from_cols(
                    Vec4::new(1.0 / w, 0.0, 0.0, 0.0),
                    Vec4::new(0.0, 1.0 / h, 0.0, 0.0),
                    Vec4::new(0.0, 0.0, -2.0 / (fa - n), 0.0),
                    Vec4::new(0.0, 0.0, -(fa + n) / (fa - n), 1.0),
                )
            }
        }
    }

    /// Whether the viewer is at infinity (orthographic): then V is the same for every point.
    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. })
    }

    /// The unit vector V from `p` toward the viewer: `normalize(eye − p)` for perspective, the
    /// constant `−forward` for orthographic (viewer at infinity).
    #[inline]
    pub fn to_viewer(&self, p: Vec3) -> Vec3 {
        if self.is_orthographic() {
            -self.forward()
        } else {
            (self.eye - p).normalize_or(-self.forward())
        }
    }

    /// Eye-space depth z0 of world point `p` (distance along the view axis).
    #[inline]
    pub fn eye_depth(&self, p: Vec3) -> f32 {
        (p - self.eye).dot(self.forward())
    }

    /// The point whose inside-ness decides whether the camera is inside the geometry
    /// ([`crate::Scene::camera_inside`]): the eye for a perspective camera, the centre of the
    /// near plane for an orthographic one (where its view volume starts).
    pub fn inside_test_point(&self) -> Vec3 {
        if self.is_orthographic() {
            self.eye + self.near * self.forward()
        } else {
            self.eye
        }
    }

    /// `clip_from_world` for an image of `width × height` pixels.
    pub fn clip_from_world(&self, width: u32, height: u32) -> Mat4 {
        self.clip_from_view(width as f32 / height as f32) * self.view_from_world()
    }

    /// Screen position (pixels, row 0 at the top, centres at +0.5) and window depth of world point
    /// `p`, or `None` if it is behind the eye (w ≤ 0).
    pub fn screen_from_world(&self, p: Vec3, width: u32, height: u32) -> Option<Vec3> {
        let c = self.clip_from_world(width, height) * p.extend(1.0);
        if c.w <= 0.0 {
            return None;
        }
        Some(crate::raster::Viewport { width, height }.to_screen(c))
    }
}
