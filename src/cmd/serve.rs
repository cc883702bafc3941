//! `shadelab serve [--port P] [--bind ADDR] [MESH.obj | SCENE.toml …]`: the explorer, a local
//! web server with one page that renders and measures the current view as its controls move
//! (`shadelab_serve`). It reads the files named here at start-up and no other; it binds the
//! loopback address unless `--bind` says otherwise.

use anyhow::{Context, Result, bail};
use shadelab_serve::App;
use shadelab_serve::http::{ServeConfig, Server};
use shadelab_serve::view::Catalog;
use std::net::IpAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Arguments of `shadelab serve`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Meshes (.obj) and scene files (.toml) the page may show besides the generators; read
    /// once, now.
    pub files: Vec<PathBuf>,
    /// Port to listen on (0: any free port, printed).
    #[arg(long, default_value_t = ServeConfig::default().port)]
    pub port: u16,
    /// Address to listen on. Anything but a loopback address exposes the page to the network.
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: IpAddr,
    /// Most connections open at once (more are answered 503).
    #[arg(long, default_value_t = ServeConfig::default().max_connections)]
    pub max_connections: usize,
    /// Seconds a client has to send a request head before its connection is closed.
    #[arg(long, default_value_t = ServeConfig::default().head_timeout.as_secs_f64())]
    pub head_timeout: f64,
}

/// Run `shadelab serve` (until interrupted).
pub fn run(a: Args) -> Result<ExitCode> {
    if a.max_connections == 0 {
        bail!("--max-connections must be at least 1");
    }
    if !(a.head_timeout.is_finite() && a.head_timeout > 0.0 && a.head_timeout <= 3600.0) {
        bail!(
            "--head-timeout must be in (0, 3600] seconds, got {}",
            a.head_timeout
        );
    }
    let catalog = Catalog::load(&a.files)?;
    for e in &catalog.entries {
        note!("serving {}", e.name());
    }
    if !a.bind.is_loopback() {
        eprintln!(
            "warning: --bind {}: the explorer is reachable from other machines",
            a.bind
        );
    }
    let config = ServeConfig {
        bind: a.bind,
        port: a.port,
        max_connections: a.max_connections,
        head_timeout: Duration::from_secs_f64(a.head_timeout),
        ..ServeConfig::default()
    };
    let server = Server::bind(App::new(catalog), config)
        .with_context(|| format!("cannot listen on {}:{}", a.bind, a.port))?;
    let addr = server.local_addr()?;
    let host = match addr.ip() {
        IpAddr::V6(v6) => format!("[{v6}]"),
        v4 => v4.to_string(),
    };
    // The address on standard output (a script or test reads it); notes on standard error.
    outln!("http://{host}:{}/", addr.port());
    note!("the explorer is running; stop it with Ctrl-C");
    server.run().context("accepting connections")?;
    Ok(ExitCode::SUCCESS)
}
