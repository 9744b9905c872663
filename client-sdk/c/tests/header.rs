//! The committed include/surfzone.h declares the library as its sources define it: every
//! exported function with the same C signature, every `#[repr(C)]` struct with the same fields
//! in the same order, every constant with its value. The header is cbindgen's output
//! (client-sdk/c/cbindgen.toml); after a change to the ABI, regenerate it with
//! `cargo install cbindgen && cbindgen --config client-sdk/c/cbindgen.toml --crate surfzone-c
//! --output client-sdk/c/include/surfzone.h`. (cbindgen is not a dependency: its `syn` features
//! would change the workspace's feature resolution and rebuild much of it for single-package
//! builds such as the Python wheel's.)

use std::path::Path;

fn squash(s: &str) -> String {
    s.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace("( ", "(")
        .replace(" )", ")")
        .replace(" ,", ",")
}

/// A Rust type of the ABI in C, as cbindgen.toml names the structs.
fn c_type(rust: &str) -> String {
    let t = squash(rust);
    let named = |n: &str| -> String {
        match n {
            "i32" => "int32_t".into(),
            "i64" => "int64_t".into(),
            "u8" => "uint8_t".into(),
            "f64" => "double".into(),
            "c_char" => "char".into(),
            "Participant" => "struct sz_participant".into(),
            "Constants" => "struct sz_constants".into(),
            "ZoneInfo" => "struct sz_zone".into(),
            "OutputInfo" => "struct sz_output".into(),
            "State" => "struct sz_session_state".into(),
            other => panic!("a type the test does not map: {other}"),
        }
    };
    if let Some(inner) = t.strip_prefix("*const ") {
        format!("const {} *", named(inner))
    } else if let Some(inner) = t.strip_prefix("*mut ") {
        format!("{} *", named(inner))
    } else {
        named(&t)
    }
}

/// `RET NAME(TYPE NAME, ...)` for every `extern "C" fn` in the crate's sources.
fn exported(src: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = src;
    while let Some(i) = rest.find("extern \"C\" fn ") {
        rest = &rest[i + "extern \"C\" fn ".len()..];
        let open = rest.find('(').expect("(");
        let name = rest[..open].trim().to_string();
        let close = open + rest[open..].find(')').expect(")");
        let args = &rest[open + 1..close];
        let body = close + rest[close..].find('{').expect("{");
        let ret = rest[close + 1..body].trim().trim_start_matches("->").trim();
        let params: Vec<String> = args
            .split(',')
            .map(str::trim)
            .filter(|a| !a.is_empty())
            .map(|a| {
                let (n, t) = a.split_once(':').expect("name: type");
                let ct = c_type(t);
                if ct.ends_with('*') {
                    format!("{ct}{}", n.trim())
                } else {
                    format!("{ct} {}", n.trim())
                }
            })
            .collect();
        let ret = if ret.is_empty() {
            "void".to_string()
        } else {
            c_type(ret)
        };
        let sep = if ret.ends_with('*') { "" } else { " " };
        let params = if params.is_empty() {
            "void".to_string()
        } else {
            params.join(", ")
        };
        out.push(squash(&format!("{ret}{sep}{name}({params})")));
        rest = &rest[body..];
    }
    out
}

#[test]
fn the_committed_header_declares_what_the_sources_export() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src: String = ["src/lib.rs", "src/window.rs"]
        .iter()
        .map(|f| std::fs::read_to_string(dir.join(f)).expect("source"))
        .collect();
    let header = std::fs::read_to_string(dir.join("include/surfzone.h")).expect("header");
    // The header's declarations, comments dropped, one a line.
    let code: String = header
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let declared: Vec<String> = code.split(';').map(squash).collect();
    let fns = exported(&src);
    assert!(fns.len() >= 30, "{} functions found", fns.len());
    for f in &fns {
        assert!(
            declared.iter().any(|d| d.ends_with(f.as_str())),
            "include/surfzone.h lacks `{f}` (regenerate it with cbindgen: see this test's doc)"
        );
    }
    let header_fns = declared
        .iter()
        .filter(|d| d.contains(" sz_") && d.contains('('))
        .count();
    assert_eq!(
        header_fns,
        fns.len(),
        "the header declares functions the sources do not export"
    );
    // Constants: `pub const SZ_X: i32 = N;` ↔ `#define SZ_X N`.
    for line in src.lines().filter(|l| l.starts_with("pub const SZ_")) {
        let (name, value) = line["pub const ".len()..]
            .split_once(": i32 = ")
            .expect("an i32 constant");
        let want = format!("#define {name} {}", value.trim_end_matches(';'));
        assert!(header.contains(&want), "include/surfzone.h lacks `{want}`");
    }
    // Structs: each #[repr(C)] struct's fields, in order.
    for (rust, c) in [
        ("Constants", "sz_constants"),
        ("ZoneInfo", "sz_zone"),
        ("OutputInfo", "sz_output"),
        ("State", "sz_session_state"),
    ] {
        let start = src.find(&format!("pub struct {rust} {{")).expect("struct");
        let body = &src[start..start + src[start..].find('}').expect("}")];
        let fields: Vec<String> = body
            .lines()
            .skip(1)
            .map(str::trim)
            .filter(|l| l.starts_with("pub "))
            .map(|l| {
                let (n, t) = l["pub ".len()..].trim_end_matches(',').split_once(':').expect("field");
                let t = t.trim();
                match t.strip_prefix('[').and_then(|a| a.strip_suffix(']')) {
                    Some(arr) => {
                        let (ty, n_) = arr.split_once(';').expect("array");
                        format!("{} {}[{}]", c_type(ty), n.trim(), n_.trim())
                    }
                    None => format!("{} {}", c_type(t), n.trim()),
                }
            })
            .collect();
        let hs = code.find(&format!("typedef struct {c} {{")).expect("typedef");
        let hbody = &code[hs..hs + code[hs..].find('}').expect("}")];
        let hfields: Vec<String> = hbody
            .split(';')
            .map(|f| squash(f.rsplit('{').next().unwrap_or("")))
            .filter(|f| !f.is_empty())
            .collect();
        assert!(fields.len() >= 5, "struct {rust}: {fields:?}");
        assert_eq!(fields, hfields, "struct {c}");
    }
}
