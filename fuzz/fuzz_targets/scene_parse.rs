//! Fuzz the scene-file parser: any text must give a scene or an error, never a panic or a hang.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        // Meshes resolve relative to a folder with no meshes in it, so references fail cleanly.
        let _ = shadelab_scene::parse_scene(text, std::path::Path::new("/nonexistent/scene.toml"));
    }
});
