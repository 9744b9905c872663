//! The jobs service on the wire: a job's outputs are fetched gzip-compressed by a client that
//! accepts it (the SDK does), plainly by one that does not, and the server address is taken in
//! the forms users write (`host:port`, `http://host:port/`).

use std::time::Duration;
use surfzone_client::{JobsClient, is_terminal, proto};
use surfzone_service::serve::{ServeOptions, start};
use tonic::codec::CompressionEncoding;

#[test]
fn fetch_is_gzip_for_clients_that_accept_it_and_urls_take_the_usual_forms() {
    let dir = std::env::temp_dir().join(format!("surfzone-jobs-wire-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let server = start(ServeOptions::loopback(dir.join("server"), 1).expect("options")).expect("server");
    let bare = server.addr.to_string();
    let scene = surfzone_service::scenes::dam_break(0.2, 0.8, 0.02, None, &Default::default(), 0.02, 0.01, "");
    // A bare host:port, and the URL with a trailing slash, reach the same server.
    let jobs = JobsClient::connect(&bare, Duration::from_secs(30)).expect("bare host:port");
    JobsClient::connect(&format!("{}/", server.url()), Duration::from_secs(30)).expect("URL with a slash");
    let id = jobs
        .submit(proto::SubmitRequest {
            scene_name: "dam.xml".into(),
            scene_xml: scene,
            files: vec![],
            tmax: 0.0,
            tout: 0.0,
        })
        .expect("submit");
    let job = jobs.watch(&id, |_| {}).expect("watch");
    assert!(is_terminal(job.state), "{job:?}");
    assert_eq!(job.state, proto::JobState::Completed as i32, "{job:?}");
    // The SDK's fetch (gzip accepted) writes the same folder a plain fetch would.
    let out = dir.join("fetched");
    let (files, bytes) = jobs.fetch(&id, &out).expect("fetch");
    assert!(files > 3 && bytes > 0, "{files} files, {bytes} bytes");
    // On the wire: the response's encoding, for a client that accepts gzip and for one that
    // does not.
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime");
    let encoding = |accept: bool| -> Option<String> {
        rt.block_on(async {
            let mut c = proto::jobs_client::JobsClient::connect(server.url())
                .await
                .expect("connect");
            if accept {
                c = c.accept_compressed(CompressionEncoding::Gzip);
            }
            let r = c
                .fetch(proto::FetchRequest {
                    id: id.clone(),
                    chunk_bytes: 0,
                })
                .await
                .expect("fetch");
            let enc = r
                .metadata()
                .get("grpc-encoding")
                .and_then(|v| v.to_str().ok())
                .map(String::from);
            let mut stream = r.into_inner();
            let mut n = 0;
            while let Some(chunk) = stream.message().await.expect("chunk") {
                n += chunk.data.len();
            }
            assert!(n > 0, "the stream carries the files");
            enc
        })
    };
    assert_eq!(encoding(true).as_deref(), Some("gzip"));
    assert_eq!(encoding(false), None, "identity for a client that does not accept gzip");
    // The clients' connections closed first: a graceful stop waits for open ones.
    drop(jobs);
    drop(rt);
    server.stop().expect("stop");
}
