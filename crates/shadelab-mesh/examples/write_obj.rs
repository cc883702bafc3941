//! Write a generator's mesh as OBJ: `cargo run --release -p shadelab-mesh --example write_obj --
//! uv-sphere-1024x512 /tmp/sphere-1m.obj` (the 1M-triangle file of benches/README.md).

use shadelab_mesh::generate::generate;
use shadelab_mesh::obj::obj_to_string;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(name), Some(path)) = (args.next(), args.next()) else {
        eprintln!("usage: write_obj GENERATOR-NAME OUT.obj");
        std::process::exit(2);
    };
    let g = generate(&name).unwrap_or_else(|e| {
        eprintln!("{name}: {e}");
        std::process::exit(2);
    });
    std::fs::write(&path, obj_to_string(&g.mesh)).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(2);
    });
    println!(
        "{path}: {} vertices, {} faces, {} triangles",
        g.mesh.positions.len(),
        g.mesh.face_count(),
        g.mesh.triangle_count()
    );
}
