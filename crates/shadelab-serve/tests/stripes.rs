//! The stripes overlay: an object-space attribute interpolated as the shading is. Under an
//! orthographic view every w is 1, so affine and perspective-correct interpolation are the same
//! and so are the stripes; under a steep perspective they differ (the stripes bend). The overlay
//! leaves the view's image and measures as they are.

use shadelab_serve::App;
use shadelab_serve::params::Settings;
use shadelab_serve::view::Catalog;

fn answer(app: &App, q: &str) -> serde_json::Value {
    app.answer(&Settings::from_query(q).unwrap())
        .expect("answers")
}

#[test]
fn stripes_bend_under_affine_interpolation_only_in_perspective() {
    let app = App::new(Catalog::default());
    let base = "mesh=plane-8x8&w=160&h=120&rot=40&light=0,0,1&stripes=1";
    let ortho_p = answer(&app, &format!("{base}&fov=0&interp=perspective"));
    let ortho_a = answer(&app, &format!("{base}&fov=0&interp=affine"));
    assert!(ortho_p["stripes"].is_string());
    assert_eq!(ortho_p["stripes"], ortho_a["stripes"]);
    let persp_p = answer(&app, &format!("{base}&fov=80&interp=perspective"));
    let persp_a = answer(&app, &format!("{base}&fov=80&interp=affine"));
    assert_ne!(persp_p["stripes"], persp_a["stripes"]);
    let plain = answer(
        &app,
        &format!("{base}&fov=80&interp=affine").replace("stripes=1", "stripes=0"),
    );
    assert!(plain["stripes"].is_null());
    assert_eq!(plain["png"], persp_a["png"]);
    assert_eq!(plain["measures"], persp_a["measures"]);
}
