//! Who is calling: the tenants' tokens (`serve --tokens FILE`), the tenant of every call, and
//! `surfzone token new`.
//!
//! The tokens file has one line per tenant, `NAME SHA256_HEX_OF_TOKEN [admin]`, `#` starting a
//! comment; the server keeps only the digests, so the file discloses no token. A call carries
//! its token as gRPC metadata `authorization: Bearer TOKEN` (a zenoh message as its attachment);
//! the server hashes what it is given and looks the digest up. Without `--tokens` every call is
//! the anonymous tenant, which sees everything (loopback use). The file is read again on SIGHUP;
//! a file that no longer reads keeps the old table, with the error logged.

use ring::digest;
use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};
use tonic::Status;
use tonic::metadata::MetadataMap;

/// The tenant a call belongs to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Tenant {
    /// The tokens file's NAME ("" for the anonymous tenant of a server without tokens).
    pub name: String,
    /// An admin sees every tenant's jobs and sessions.
    pub admin: bool,
}

impl Tenant {
    /// The caller of a server without tokens.
    pub fn anonymous() -> Tenant {
        Tenant {
            name: String::new(),
            admin: true,
        }
    }

    /// Whether this tenant may see work created by `owner`.
    pub fn sees(&self, owner: &str) -> bool {
        self.admin || self.name == owner
    }
}

#[derive(Debug, Clone)]
struct Entry {
    name: String,
    digest: [u8; 32],
    admin: bool,
}

/// A parsed tokens file.
#[derive(Debug, Clone, Default)]
pub struct TokenTable {
    entries: Vec<Entry>,
}

/// A tenant name as the tokens file allows it: letters, digits, `_`, `-`, `.`, 1 to 64 long.
pub fn check_name(name: &str) -> Result<(), String> {
    let ok = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "tenant name {name:?}: 1 to 64 letters, digits, '_', '-' or '.'"
        ))
    }
}

fn sha256(bytes: &[u8]) -> [u8; 32] {
    let d = digest::digest(&digest::SHA256, bytes);
    let mut out = [0u8; 32];
    out.copy_from_slice(d.as_ref());
    out
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(s: &str) -> Option<[u8; 32]> {
    if s.len() != 64 || !s.is_ascii() {
        return None;
    }
    let mut out = [0u8; 32];
    for (i, o) in out.iter_mut().enumerate() {
        *o = u8::from_str_radix(&s[2 * i..2 * i + 2], 16).ok()?;
    }
    Some(out)
}

impl TokenTable {
    /// Reads a tokens file's text; `path` names it in errors (`FILE:LINE: rule`).
    pub fn parse(text: &str, path: &Path) -> Result<TokenTable, String> {
        let mut entries: Vec<Entry> = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let at = format!("{}:{}", path.display(), k + 1);
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let words: Vec<&str> = line.split_whitespace().collect();
            let admin = match words.get(2) {
                None => false,
                Some(&"admin") => true,
                Some(w) => return Err(format!("{at}: {w:?}: the third word may only be 'admin'")),
            };
            if words.len() < 2 || words.len() > 3 {
                return Err(format!("{at}: a line is NAME SHA256_HEX [admin]"));
            }
            check_name(words[0]).map_err(|e| format!("{at}: {e}"))?;
            let digest = unhex(words[1]).ok_or_else(|| {
                format!(
                    "{at}: {:?} is not a SHA-256 digest (64 hexadecimal digits; `surfzone token new NAME` makes one)",
                    words[1]
                )
            })?;
            if entries.iter().any(|e| e.name == words[0]) {
                return Err(format!("{at}: tenant {} named twice", words[0]));
            }
            if entries.iter().any(|e| e.digest == digest) {
                return Err(format!("{at}: the same token digest is given to two tenants"));
            }
            entries.push(Entry {
                name: words[0].to_string(),
                digest,
                admin,
            });
        }
        Ok(TokenTable { entries })
    }

    pub fn read(path: &Path) -> Result<TokenTable, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("--tokens {}: {e}", path.display()))?;
        TokenTable::parse(&text, path)
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The tenant whose token this is.
    pub fn tenant(&self, token: &str) -> Option<Tenant> {
        let d = sha256(token.as_bytes());
        // Every entry is compared, each over all its bytes (no early exit on a mismatch).
        let mut found = None;
        for e in &self.entries {
            if e.digest.iter().zip(&d).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0 {
                found = Some(Tenant {
                    name: e.name.clone(),
                    admin: e.admin,
                });
            }
        }
        found
    }
}

/// A fresh token for tenant `name` and the tokens file's line for it.
pub fn new_token(name: &str, admin: bool) -> Result<(String, String), String> {
    check_name(name)?;
    let mut bytes = [0u8; 32];
    ring::rand::SecureRandom::fill(&ring::rand::SystemRandom::new(), &mut bytes)
        .map_err(|_| "the system's random source failed".to_string())?;
    let token = format!("szt_{}", hex(&bytes));
    let line = format!(
        "{name} {}{}",
        hex(&sha256(token.as_bytes())),
        if admin { " admin" } else { "" }
    );
    Ok((token, line))
}

/// The server's view of the tokens: none (every call anonymous) or a file's table.
#[derive(Debug)]
pub struct Auth {
    path: Option<PathBuf>,
    table: RwLock<TokenTable>,
}

impl Auth {
    /// No tokens: every call is the anonymous tenant.
    pub fn open_door() -> Arc<Auth> {
        Arc::new(Auth {
            path: None,
            table: RwLock::new(TokenTable::default()),
        })
    }

    /// The tokens in `path` (refused when it does not read, or names no tenant).
    pub fn from_file(path: &Path) -> Result<Arc<Auth>, String> {
        let table = TokenTable::read(path)?;
        if table.is_empty() {
            return Err(format!("--tokens {}: names no tenant", path.display()));
        }
        Ok(Arc::new(Auth {
            path: Some(path.to_path_buf()),
            table: RwLock::new(table),
        }))
    }

    pub fn enabled(&self) -> bool {
        self.path.is_some()
    }

    /// Reads the tokens file again (SIGHUP); on an error the old table stays.
    pub fn reload(&self) -> Result<usize, String> {
        let Some(path) = &self.path else {
            return Ok(0);
        };
        let table = TokenTable::read(path)?;
        let n = table.len();
        *self.table.write().map_err(|_| "token table poisoned".to_string())? = table;
        Ok(n)
    }

    /// The tenant of a token (a zenoh message's attachment); None for an unknown token.
    pub fn tenant_of(&self, token: Option<&str>) -> Option<Tenant> {
        if !self.enabled() {
            return Some(Tenant::anonymous());
        }
        let table = self.table.read().ok()?;
        table.tenant(token?)
    }

    /// The tenant of a gRPC call, from its `authorization: Bearer TOKEN` metadata.
    pub fn authenticate(&self, md: &MetadataMap) -> Result<Tenant, Status> {
        if !self.enabled() {
            return Ok(Tenant::anonymous());
        }
        let value = md
            .get("authorization")
            .ok_or_else(|| Status::unauthenticated("no token: send `authorization: Bearer TOKEN`"))?;
        let token = value
            .to_str()
            .ok()
            .and_then(|v| v.strip_prefix("Bearer ").or_else(|| v.strip_prefix("bearer ")))
            .map(str::trim)
            .ok_or_else(|| Status::unauthenticated("authorization: not `Bearer TOKEN`"))?;
        self.tenant_of(Some(token))
            .ok_or_else(|| Status::unauthenticated("the token is not known to this server"))
    }
}

/// The interceptor every coupling and jobs call passes: it sets the call's [`Tenant`] in the
/// request's extensions, or refuses it `UNAUTHENTICATED` (logged with the peer, never the token).
#[derive(Clone)]
pub struct Gate(pub Arc<Auth>);

impl tonic::service::Interceptor for Gate {
    fn call(&mut self, mut req: tonic::Request<()>) -> Result<tonic::Request<()>, Status> {
        match self.0.authenticate(req.metadata()) {
            Ok(t) => {
                req.extensions_mut().insert(t);
                Ok(req)
            }
            Err(s) => {
                let peer = req.remote_addr().map(|a| a.to_string()).unwrap_or_default();
                tracing::warn!(peer = %peer, reason = %s.message(), "call refused: UNAUTHENTICATED");
                Err(s)
            }
        }
    }
}

/// The tenant the gate set on a request.
pub fn tenant<T>(req: &tonic::Request<T>) -> Result<Tenant, Status> {
    req.extensions()
        .get::<Tenant>()
        .cloned()
        .ok_or_else(|| Status::unauthenticated("the call did not pass the server's token check"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_token_is_found_by_its_line_and_no_other() {
        let (tok, line) = new_token("lab-1", false).unwrap();
        let (_, admin_line) = new_token("ops", true).unwrap();
        let t = TokenTable::parse(
            &format!("# tenants\n{line}\n\n{admin_line}  # the admin\n"),
            Path::new("t"),
        )
        .unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(
            t.tenant(&tok),
            Some(Tenant {
                name: "lab-1".into(),
                admin: false
            })
        );
        assert_eq!(t.tenant("szt_wrong"), None);
        assert_eq!(t.tenant(""), None);
    }

    #[test]
    fn bad_lines_name_their_line_and_rule() {
        let p = Path::new("tokens.txt");
        let d = "ab".repeat(32);
        for (text, want) in [
            ("a\n", "tokens.txt:1: a line is NAME"),
            (&format!("# x\nbad/name {d}\n")[..], "tokens.txt:2: tenant name"),
            ("a 1234\n", "not a SHA-256 digest"),
            (&format!("a {d} root\n")[..], "may only be 'admin'"),
            (
                &format!("a {d}\na {}\n", "cd".repeat(32))[..],
                "tokens.txt:2: tenant a named twice",
            ),
            (&format!("a {d}\nb {d}\n")[..], "two tenants"),
        ] {
            let e = TokenTable::parse(text, p).unwrap_err();
            assert!(e.contains(want), "{text:?}: {e}");
        }
    }
}
