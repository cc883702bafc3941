//! Fuzz the OBJ loader: any bytes must give a valid mesh or an error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::io::Write;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir();
    let path = dir.join(format!("shadelab-fuzz-{}.obj", std::process::id()));
    let mut f = std::fs::File::create(&path).expect("temp file");
    f.write_all(data).expect("write temp file");
    drop(f);
    if let Ok(loaded) = shadelab_mesh::obj::load_obj(&path) {
        loaded.mesh.validate().expect("a loaded mesh is valid");
    }
});
