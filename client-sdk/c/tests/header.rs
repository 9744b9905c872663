//! The committed include/surfzone.h is cbindgen's output for this crate as it stands. After a
//! change to the ABI, regenerate it with
//! `SURFZONE_WRITE_HEADER=1 cargo test --release -p surfzone-c --test header`.

#[test]
fn the_committed_header_is_cbindgens_output() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate")
        .write(&mut out);
    let generated = String::from_utf8(out).expect("utf-8");
    let path = dir.join("include/surfzone.h");
    if std::env::var_os("SURFZONE_WRITE_HEADER").is_some() {
        std::fs::write(&path, &generated).expect("write the header");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/surfzone.h is not cbindgen's output for src/: regenerate it with \
         SURFZONE_WRITE_HEADER=1 cargo test --release -p surfzone-c --test header"
    );
}
