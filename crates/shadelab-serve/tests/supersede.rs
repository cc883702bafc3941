//! A view request that arrives while another is being worked on supersedes it: the older one
//! stops (between the renderer's tiles or between measures) and answers `Superseded` (409 over
//! HTTP), the newer one is answered in full; no queue of stale frames.

use shadelab_serve::App;
use shadelab_serve::params::Settings;
use shadelab_serve::view::{Catalog, ViewError};
use std::sync::Arc;

#[test]
fn a_newer_view_supersedes_the_one_in_progress() {
    let app = Arc::new(App::new(Catalog::default()));
    // A large view, so that the newer request surely arrives while it is in progress.
    let old = Settings::from_query("mesh=uv-sphere-256x128&w=2400&h=1800").unwrap();
    let worker = {
        let app = app.clone();
        std::thread::spawn(move || app.answer(&old))
    };
    while !app.busy() {
        assert!(
            !worker.is_finished(),
            "the first view ended before it was seen working"
        );
        std::thread::yield_now();
    }
    let new = Settings::from_query("mesh=cube&w=64&h=48").unwrap();
    let answer = app.answer(&new).expect("the newer view is answered");
    assert_eq!(answer["mesh"], "cube");
    assert!(matches!(worker.join().unwrap(), Err(ViewError::Superseded)));
    // Nothing left over: the next view is answered as usual.
    assert!(app.answer(&new).is_ok());
}
