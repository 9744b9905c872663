//! What `serve` shows to the network: its TLS identity (`--tls-cert`, `--tls-key`, and
//! `--tls-client-ca` for mutual TLS) and the rule that keeps an open server off a network: on a
//! non-loopback address gRPC needs TLS **and** tokens, and zenoh (which surfzone runs over plain
//! TCP) is refused, unless `--insecure` says the network is trusted.

use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};

/// The server's certificate and key (PEM), and the CA its clients' certificates must chain to.
#[derive(Debug, Clone)]
pub struct TlsFiles {
    pub cert: PathBuf,
    pub key: PathBuf,
    /// Mutual TLS: only clients with a certificate from this CA connect.
    pub client_ca: Option<PathBuf>,
}

fn read(flag: &str, p: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(p).map_err(|e| format!("{flag} {}: {e}", p.display()))
}

impl TlsFiles {
    /// tonic's server TLS configuration from the files.
    pub fn server_config(&self) -> Result<tonic::transport::ServerTlsConfig, String> {
        use tonic::transport::{Certificate, Identity, ServerTlsConfig};
        let cert = read("--tls-cert", &self.cert)?;
        let key = read("--tls-key", &self.key)?;
        for (flag, bytes, what) in [("--tls-cert", &cert, "CERTIFICATE"), ("--tls-key", &key, "PRIVATE KEY")] {
            if !String::from_utf8_lossy(bytes).contains(&format!("{what}-----")) {
                return Err(format!("{flag}: not a PEM file holding a {what}"));
            }
        }
        let mut c = ServerTlsConfig::new().identity(Identity::from_pem(cert, key));
        if let Some(ca) = &self.client_ca {
            let ca = read("--tls-client-ca", ca)?;
            if !String::from_utf8_lossy(&ca).contains("CERTIFICATE-----") {
                return Err("--tls-client-ca: not a PEM file holding a CERTIFICATE".into());
            }
            c = c.client_ca_root(Certificate::from_pem(ca));
        }
        Ok(c)
    }
}

/// Whether a zenoh endpoint (`tcp/HOST:PORT`) is on the loopback.
pub fn zenoh_loopback(endpoint: &str) -> bool {
    let addr = endpoint.split_once('/').map_or(endpoint, |(_, a)| a);
    let addr = addr.split('#').next().unwrap_or(addr);
    let host = match addr.rsplit_once(':') {
        Some((h, _)) => h,
        None => addr,
    };
    let host = host.trim_start_matches('[').trim_end_matches(']');
    host == "localhost" || host.parse::<IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

/// Refuses an exposure the flags do not make safe; the message says what to add.
pub fn check(grpc: SocketAddr, tls: bool, tokens: bool, zenoh: &[String], insecure: bool) -> Result<(), String> {
    let guarded = grpc.ip().is_loopback() || (tls && tokens);
    if insecure {
        if !guarded {
            tracing::warn!(addr = %grpc, tls, tokens, "--insecure: serving a non-loopback address without TLS and tokens");
        }
        return Ok(());
    }
    if !guarded {
        let mut missing = Vec::new();
        if !tls {
            missing.push("TLS (--tls-cert and --tls-key)");
        }
        if !tokens {
            missing.push("tokens (--tokens FILE)");
        }
        return Err(format!(
            "--grpc {grpc}: not a loopback address, and the server has no {}: anyone who reaches \
             the port could read, submit and cancel jobs and hold sessions. Add them, listen on \
             127.0.0.1, or pass --insecure on a network you trust",
            missing.join(" and no ")
        ));
    }
    if let Some(e) = zenoh.iter().find(|e| !zenoh_loopback(e)) {
        return Err(format!(
            "zenoh endpoint {e}: not a loopback address; surfzone's zenoh runs without TLS, so \
             its windows would cross the network in the clear. Use a loopback endpoint, \
             `--zenoh-listen none` (gRPC carries the windows then), or --insecure on a network \
             you trust"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_loopback_endpoints_count_as_loopback() {
        for e in [
            "tcp/127.0.0.1:7447",
            "tcp/localhost:7447",
            "tcp/[::1]:7447",
            "tcp/127.3.2.1:1",
        ] {
            assert!(zenoh_loopback(e), "{e}");
        }
        for e in [
            "tcp/0.0.0.0:7447",
            "tcp/10.0.0.2:7447",
            "tcp/[::]:7447",
            "tcp/example.org:7447",
        ] {
            assert!(!zenoh_loopback(e), "{e}");
        }
    }

    #[test]
    fn an_open_address_needs_tls_and_tokens_or_insecure() {
        let open: SocketAddr = "0.0.0.0:50051".parse().unwrap();
        let lo: SocketAddr = "127.0.0.1:50051".parse().unwrap();
        let z = ["tcp/127.0.0.1:7447".to_string()];
        assert!(check(lo, false, false, &z, false).is_ok());
        let e = check(open, false, true, &z, false).unwrap_err();
        assert!(e.contains("no TLS") && e.contains("--insecure"), "{e}");
        let e = check(open, true, false, &z, false).unwrap_err();
        assert!(e.contains("no tokens"), "{e}");
        assert!(check(open, true, true, &z, false).is_ok());
        assert!(check(open, false, false, &z, true).is_ok());
        let e = check(lo, true, true, &["tcp/0.0.0.0:7447".into()], false).unwrap_err();
        assert!(e.contains("zenoh endpoint tcp/0.0.0.0:7447"), "{e}");
    }
}
