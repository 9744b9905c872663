//! How a client reaches a server: the URL's forms, TLS (`https://`; a private CA with `ca`, a
//! client certificate for mutual TLS with `cert` and `key`) and the tenant's token, sent on
//! every call as `authorization: Bearer TOKEN` (and as every zenoh message's attachment).
//!
//! [`ConnectOptions::from_env`] reads what the CLI, the Python and C SDKs and the example
//! models share: `SURFZONE_TOKEN` (the token itself) or `SURFZONE_TOKEN_FILE` (a file whose
//! first line is the token), `SURFZONE_CA`, `SURFZONE_TLS_CERT`, `SURFZONE_TLS_KEY`.

use crate::Error;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tokio::runtime::Runtime;
use tonic::metadata::{Ascii, MetadataValue};
use tonic::service::interceptor::InterceptedService;
use tonic::transport::{Certificate, Channel, ClientTlsConfig, Endpoint, Identity};

/// TLS and the token a client connects with.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConnectOptions {
    /// A PEM CA certificate to trust (a private CA); without it `https://` trusts the
    /// system's roots.
    pub ca: Option<PathBuf>,
    /// The client's PEM certificate and key, for a server that asks for mutual TLS.
    pub cert: Option<PathBuf>,
    pub key: Option<PathBuf>,
    /// The tenant's token.
    pub token: Option<String>,
    /// The name the server's certificate must carry, where it is not the URL's host.
    pub domain: Option<String>,
}

/// A token file's token: its first line that is not empty or a `#` comment, trimmed.
pub fn read_token_file(path: &Path) -> Result<String, Error> {
    let text =
        std::fs::read_to_string(path).map_err(|e| Error::Config(format!("token file {}: {e}", path.display())))?;
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_string)
        .ok_or_else(|| Error::Config(format!("token file {}: holds no token", path.display())))
}

fn env_path(name: &str) -> Option<PathBuf> {
    std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from)
}

impl ConnectOptions {
    /// The options the environment gives (see the module's doc); none set, none used.
    pub fn from_env() -> Result<ConnectOptions, Error> {
        let token = match std::env::var("SURFZONE_TOKEN").ok().filter(|t| !t.trim().is_empty()) {
            Some(t) => Some(t.trim().to_string()),
            None => env_path("SURFZONE_TOKEN_FILE")
                .map(|p| read_token_file(&p))
                .transpose()?,
        };
        Ok(ConnectOptions {
            ca: env_path("SURFZONE_CA"),
            cert: env_path("SURFZONE_TLS_CERT"),
            key: env_path("SURFZONE_TLS_KEY"),
            token,
            domain: None,
        })
    }

    /// These options, each unset one taken from the environment.
    pub fn or_env(self) -> Result<ConnectOptions, Error> {
        let env = ConnectOptions::from_env()?;
        Ok(ConnectOptions {
            ca: self.ca.or(env.ca),
            cert: self.cert.or(env.cert),
            key: self.key.or(env.key),
            token: self.token.or(env.token),
            domain: self.domain.or(env.domain),
        })
    }

    fn tls(&self, url: &str) -> Result<Option<ClientTlsConfig>, Error> {
        let https = url.starts_with("https://");
        if !https {
            if self.ca.is_some() || self.cert.is_some() {
                return Err(Error::Config(format!(
                    "{url}: a CA or client certificate is given, so the URL must be https://"
                )));
            }
            return Ok(None);
        }
        let read =
            |what: &str, p: &Path| std::fs::read(p).map_err(|e| Error::Config(format!("{what} {}: {e}", p.display())));
        let mut c = ClientTlsConfig::new();
        c = match &self.ca {
            Some(p) => c.ca_certificate(Certificate::from_pem(read("CA", p)?)),
            None => c.with_native_roots(),
        };
        match (&self.cert, &self.key) {
            (Some(cert), Some(key)) => {
                c = c.identity(Identity::from_pem(
                    read("client certificate", cert)?,
                    read("client key", key)?,
                ));
            }
            (None, None) => {}
            _ => {
                return Err(Error::Config(
                    "mutual TLS needs both the client certificate and its key".into(),
                ));
            }
        }
        if let Some(d) = &self.domain {
            c = c.domain_name(d.clone());
        }
        Ok(Some(c))
    }

    fn bearer(&self) -> Result<Bearer, Error> {
        match &self.token {
            None => Ok(Bearer(None)),
            Some(t) => format!("Bearer {t}")
                .parse::<MetadataValue<Ascii>>()
                .map(|v| Bearer(Some(v)))
                .map_err(|_| Error::Config("the token holds characters a gRPC header cannot carry".into())),
        }
    }
}

/// Puts the tenant's token on every call.
#[derive(Clone, Debug)]
pub struct Bearer(Option<MetadataValue<Ascii>>);

impl tonic::service::Interceptor for Bearer {
    fn call(&mut self, mut req: tonic::Request<()>) -> Result<tonic::Request<()>, tonic::Status> {
        if let Some(v) = &self.0 {
            req.metadata_mut().insert("authorization", v.clone());
        }
        Ok(req)
    }
}

/// The channel every client call goes over.
pub type Transport = InterceptedService<Channel, Bearer>;

/// A server address as users write it: `http://host:port`, `https://…`, or a bare `host:port`
/// (read as `http://host:port`), with or without a trailing slash. Every command and the SDKs
/// take the same forms.
pub fn server_url(url: &str) -> String {
    let u = url.trim().trim_end_matches('/');
    if u.contains("://") {
        u.to_string()
    } else {
        format!("http://{u}")
    }
}

pub(crate) fn channel(rt: &Runtime, url: &str, timeout: Duration, opts: &ConnectOptions) -> Result<Transport, Error> {
    let connect = |message: String| Error::Connect {
        url: url.into(),
        message,
    };
    let full = server_url(url);
    let mut ep = Endpoint::from_shared(full.clone())
        .map_err(|e| connect(e.to_string()))?
        .connect_timeout(timeout)
        .tcp_nodelay(true);
    if let Some(tls) = opts.tls(&full)? {
        ep = ep.tls_config(tls).map_err(|e| connect(format!("TLS: {e}")))?;
    }
    let bearer = opts.bearer()?;
    let ch = rt
        .block_on(async { tokio::time::timeout(timeout, ep.connect()).await })
        .map_err(|_| Error::Timeout {
            what: format!("connect to {url}"),
            after: timeout,
        })?
        .map_err(|e| connect(format!("{e}: {}", source_chain(&e))))?;
    Ok(InterceptedService::new(ch, bearer))
}

fn source_chain(e: &dyn std::error::Error) -> String {
    let mut s = String::new();
    let mut cur = e.source();
    while let Some(c) = cur {
        s.push_str(&c.to_string());
        s.push(' ');
        cur = c.source();
    }
    s
}

/// The server's health service's answer for the whole server (`SERVING`, `NOT_SERVING`, …);
/// needs no token.
pub fn health(url: &str, timeout: Duration, opts: &ConnectOptions) -> Result<String, Error> {
    use tonic_health::pb::{HealthCheckRequest, health_client::HealthClient};
    let rt = crate::runtime()?;
    let ch = channel(&rt, url, timeout, opts)?;
    let mut c = HealthClient::new(ch);
    let r = crate::call(
        &rt,
        "Health.Check",
        timeout,
        c.check(HealthCheckRequest { service: String::new() }),
    )?;
    Ok(r.status().as_str_name().to_string())
}
