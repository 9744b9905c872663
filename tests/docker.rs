//! The container image's recipe against the workspace it builds: the machines here have no
//! container engine, so `docker build` cannot run in CI, but what makes it fail first can be
//! checked. Every workspace member's folder must be copied into the build stage (cargo refuses
//! a workspace with a missing member), the build image's Rust must be the workspace's
//! `rust-version`, and the compose file must start the image's server with TLS and tokens from a
//! read-only volume, its job store on a volume, as a non-root user on a read-only root
//! filesystem, with a health check.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace root")
}

fn read(path: &str) -> String {
    std::fs::read_to_string(root().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The quoted strings of the workspace manifest's `members = [...]`.
fn members(manifest: &str) -> Vec<String> {
    let start = manifest.find("members = [").expect("a members list") + "members = [".len();
    let end = start + manifest[start..].find(']').expect("the list's end");
    manifest[start..end]
        .split(',')
        .map(|m| m.trim().trim_matches('"').to_string())
        .filter(|m| !m.is_empty())
        .collect()
}

#[test]
fn the_image_copies_every_member_and_uses_the_workspace_toolchain() {
    let manifest = read("Cargo.toml");
    let dockerfile = read("docker/Dockerfile");
    let copied: Vec<&str> = dockerfile
        .lines()
        .filter_map(|l| l.strip_prefix("COPY "))
        .filter(|l| !l.starts_with("--from"))
        .flat_map(|l| {
            let words: Vec<&str> = l.split_whitespace().collect();
            words[..words.len() - 1].to_vec()
        })
        .collect();
    for m in members(&manifest) {
        let top = m.split('/').next().expect("a folder");
        assert!(
            copied
                .iter()
                .any(|c| c.trim_end_matches('/') == top || c.trim_end_matches('/') == m),
            "workspace member {m} is not copied into the build stage (COPY lines: {copied:?})"
        );
    }
    for file in ["Cargo.toml", "Cargo.lock"] {
        assert!(copied.contains(&file), "{file} is not copied into the build stage");
    }
    let version = manifest
        .lines()
        .find_map(|l| l.strip_prefix("rust-version = "))
        .expect("the workspace's rust-version")
        .trim_matches('"');
    assert!(
        dockerfile.contains(&format!("FROM rust:{version}-")),
        "the build stage's Rust is not the workspace's rust-version {version}"
    );
    assert!(
        dockerfile.contains("--bin surfzone") && dockerfile.contains("ENTRYPOINT"),
        "the image builds and runs the surfzone binary"
    );
}

#[test]
fn compose_serves_on_all_interfaces_with_tls_tokens_and_a_persistent_job_store() {
    let compose = read("docker/compose.yaml");
    let dockerfile = read("docker/Dockerfile");
    for text in [&compose, &dockerfile] {
        assert!(text.contains(r#""serve""#), "the server is the default command");
        assert!(
            text.contains("0.0.0.0:50051"),
            "inside a container the server must listen beyond loopback for a published port to reach it"
        );
        // Off the loopback `serve` refuses to start without TLS and tokens (issue 43).
        for flag in ["--tls-cert", "--tls-key", "--tokens"] {
            assert!(
                text.contains(&format!(r#""{flag}", "/etc/surfzone/"#)),
                "{flag} from /etc/surfzone"
            );
        }
        assert!(
            !text.contains(r#""--insecure""#),
            "the image serves securely by default"
        );
        assert!(
            text.contains(r#""--zenoh-listen", "none""#),
            "zenoh has no TLS: off by default"
        );
        assert!(text.contains(r#""--data", "/data""#), "jobs live under /data");
        assert!(
            text.contains(r#""surfzone", "health", "--server", "https://localhost:50051""#),
            "a health check through the health service"
        );
    }
    assert!(dockerfile.contains("HEALTHCHECK") && dockerfile.contains("USER surfzone"));
    assert!(
        compose.contains("surfzone-data:/data"),
        "the job store is a named volume, so jobs outlive the container"
    );
    assert!(
        compose.contains("./secrets:/etc/surfzone:ro"),
        "certificates and tokens from a read-only volume"
    );
    assert!(
        compose.contains("read_only: true") && compose.contains("user: surfzone"),
        "a non-root user on a read-only root filesystem"
    );
    // The server's flags as the command line defines them (a renamed flag would break the image).
    let args = read("server/daemon/src/network.rs");
    for flag in [
        "grpc",
        "zenoh_listen",
        "data",
        "max_jobs",
        "tls_cert",
        "tls_key",
        "tokens",
    ] {
        assert!(args.contains(&format!("{flag}:")), "`surfzone serve` has no --{flag}");
    }
    let main = read("server/daemon/src/main.rs");
    assert!(main.contains("Health {"), "`surfzone health` is the probe");
}
