//! The coupling server over loopback gRPC, with a real server (in-process, real sockets) and the
//! client SDK: the protocol's refusals, a vanished peer, idempotent re-sends, and the two
//! transports giving the same run (issue 6). The three coupled cases of `surfzone demo coupled`
//! run end to end in `validation.rs`, with the other reduced validations.

use std::time::Duration;
use surfzone_client::{Error, Participant, proto};
use surfzone_service::scenes::open_box::{BoxEnd, BoxInlet, BoxSpec, box_swl, box_with};
use surfzone_service::serve::{ServeOptions, ServerHandle, start};

const DP: f64 = 0.025;
const DEPTH: f64 = 0.3;

fn server(name: &str) -> ServerHandle {
    let dir = surfzone_tests::scratch(name);
    start(ServeOptions::loopback(dir, 1).expect("options")).expect("server starts")
}

/// A coarse coupled box (dp 0.025 m, about 900 particles): cheap windows.
fn scene() -> String {
    box_with(&BoxSpec {
        dp: DP,
        depth: DEPTH,
        period: 1.3,
        height: 0.02,
        length: 1.0,
        inlet: BoxInlet::Coupled,
        end: BoxEnd::Wall,
        gauges: vec![0.5],
        time_max: 10.0,
        coefh: surfzone_service::scenes::open_box::DEFAULT_COEFH,
    })
}

fn constants(open: &proto::OpenSessionReply) -> proto::Constants {
    let mut c = open.constants.expect("constants");
    c.frame = Some(proto::Frame {
        x_offset: 0.0,
        datum: proto::VerticalDatum::Swl as i32,
    });
    c
}

fn handshake(p: &mut Participant, c: proto::Constants) -> Result<proto::HandshakeReply, Error> {
    p.handshake(proto::HandshakeRequest {
        constants: Some(c),
        tick_seconds: 1e-6,
        window_ticks: 20_000,
        end_tick: 1_000_000,
        feedback: vec![proto::FeedbackPoints {
            zone: 0,
            xi: vec![0.1, 0.2],
        }],
        ..Default::default()
    })
}

/// Still-water samples for the next window: η = 0, u = w = 0 at both ends.
fn still(p: &Participant) -> Vec<proto::ZoneSample> {
    p.still_samples(0)
}

fn refused_message(r: Result<impl std::fmt::Debug, Error>) -> String {
    match r {
        Err(Error::Refused { message, .. }) => message,
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn mismatched_constants_are_refused_naming_the_field() {
    let srv = server("coupling-constants");
    let mut p = Participant::connect(&srv.url(), Duration::from_secs(30)).expect("connect");
    let open = p
        .open_session(&scene(), vec![], "c", Duration::from_secs(30))
        .expect("open");
    let c = open.constants.expect("constants");
    assert_eq!(c.g, 9.81);
    assert!((c.swl - box_swl(DP, DEPTH)).abs() < 1e-12);
    let mut bad = constants(&open);
    bad.g = 9.80665;
    let m = refused_message(handshake(&mut p, bad));
    assert!(m.contains("constants.g") && m.contains("9.80665"), "{m}");
    let mut bad = constants(&open);
    bad.depth += 0.01;
    assert!(refused_message(handshake(&mut p, bad)).contains("constants.depth"));
    let mut bad = constants(&open);
    bad.frame = None;
    assert!(refused_message(handshake(&mut p, bad)).contains("constants.frame"));
    // The right constants pass, and the layout comes back.
    let reply = handshake(&mut p, constants(&open)).expect("handshake");
    assert_eq!(reply.windows, 50);
    assert_eq!(reply.zones[0].z.len(), 16);
    let xi = &reply.zones[0].velocity_xi;
    assert!(
        xi.len() > 1 && xi[0] < 0.0 && xi[xi.len() - 1] == 0.0,
        "the buffer's grid: {xi:?}"
    );
    // A scene without a coupled zone is refused at open.
    let plain = scene().replace(r#"mode="coupled""#, r#"mode="wave""#);
    let m = refused_message(p.open_session(&plain, vec![], "x", Duration::from_secs(5)));
    assert!(m.contains("scene_xml"), "{m}");
}

#[test]
fn bad_windows_are_refused_and_resends_answered_once() {
    let srv = server("coupling-windows");
    let mut p = Participant::connect(&srv.url(), Duration::from_secs(60)).expect("connect");
    let open = p
        .open_session(&scene(), vec![], "w", Duration::from_secs(30))
        .expect("open");
    handshake(&mut p, constants(&open)).expect("handshake");

    // NaN in u: refused, naming the sample and the index.
    let mut s = still(&p);
    s[1].u[3] = f64::NAN;
    p.write_zone(0, s);
    let m = refused_message(p.advance());
    assert!(m.contains("zones[0].samples[1].u[3]") && m.contains("NaN"), "{m}");
    // The failed advance did not count: window 0 is still next. Wrong array sizes.
    assert_eq!(p.window(), 0);
    let mut s = still(&p);
    s[0].eta.push(0.0);
    p.write_zone(0, s);
    let m = refused_message(p.advance());
    assert!(m.contains("zones[0].samples[0].eta"), "{m}");
    // Samples that do not cover the window.
    let mut s = still(&p);
    s[1].tick -= 1;
    p.write_zone(0, s);
    assert!(refused_message(p.advance()).contains("zones[0].samples"));

    // A good window runs; its re-send (a new stream, attempt 1) is answered from the record.
    p.write_zone(0, still(&p));
    let first = p.advance().expect("window 0");
    assert!(!first.replayed && first.sph_steps > 0);
    assert_eq!(first.feedback[0].eta.len(), 2);
    assert!(
        first.feedback[0].eta.iter().all(|e| e.abs() < 0.5 * DP),
        "{:?}",
        first.feedback[0].eta
    );
    p.reconnect().expect("reconnect");
    let again = p.resend().expect("re-sent window 0");
    assert!(again.replayed && again.attempt == 1);
    assert_eq!(again.sph_steps, first.sph_steps);
    let st = p.state().expect("state");
    assert_eq!(st.windows_done, 1);
    assert_eq!(st.sph_steps, first.sph_steps);

    // Windows must follow one by one: window 1 is next, so a window numbered 3 is refused.
    p.write_zone(0, still(&p));
    let out = p.advance().expect("window 1");
    assert_eq!(out.window, 1);
    let st = p.state().expect("state");
    assert_eq!(st.windows_done, 2);
    let closed = p.finalize().expect("close");
    assert_eq!(closed.status, proto::SessionStatus::Closed as i32);
}

#[test]
fn out_of_order_windows_are_refused() {
    let srv = server("coupling-order");
    let mut p = Participant::connect(&srv.url(), Duration::from_secs(60)).expect("connect");
    let open = p
        .open_session(&scene(), vec![], "o", Duration::from_secs(30))
        .expect("open");
    handshake(&mut p, constants(&open)).expect("handshake");
    for _ in 0..2 {
        p.write_zone(0, still(&p));
        p.advance().expect("window");
    }
    // Window 0 again is neither the last window (a re-send) nor the next: refused.
    let m = refused_message(p.send_window(window(&p, 0)));
    assert!(m.contains("window: expected 2"), "{m}");
    // A window whose ticks do not match its number.
    let mut w = window(&p, 2);
    w.start_tick += 1;
    assert!(refused_message(p.send_window(w)).contains("start_tick"));
}

/// A hand-made still-water window `k` of `p`'s session (20 000-tick windows).
fn window(p: &Participant, k: u64) -> proto::WindowInput {
    let z = &p.zones()[0];
    let nu = z.velocity_xi.len() * z.section.len() * z.z.len();
    let (t0, t1) = (k as i64 * 20_000, (k as i64 + 1) * 20_000);
    proto::WindowInput {
        window: k,
        start_tick: t0,
        end_tick: t1,
        zones: vec![proto::ZoneInput {
            zone: 0,
            samples: [t0, t1]
                .iter()
                .map(|&tick| proto::ZoneSample {
                    tick,
                    eta: vec![0.0; z.eta_xi.len()],
                    u: vec![0.0; nu],
                    w: vec![],
                })
                .collect(),
        }],
        ..Default::default()
    }
}

#[test]
fn a_vanished_peer_fails_the_session_within_its_timeout() {
    let srv = server("coupling-vanish");
    let url = srv.url();
    let (session, w1) = {
        let mut p = Participant::connect(&url, Duration::from_secs(30)).expect("connect");
        let open = p
            .open_session(&scene(), vec![], "v", Duration::from_millis(1500))
            .expect("open");
        handshake(&mut p, constants(&open)).expect("handshake");
        p.write_zone(0, still(&p));
        p.advance().expect("window 0");
        (p.session().to_string(), window(&p, 1))
        // The participant is dropped here without closing: the peer vanished.
    };
    let mut q = Participant::connect(&url, Duration::from_secs(10)).expect("connect");
    q.attach(&session);
    let start = std::time::Instant::now();
    let st = loop {
        let st = q.state().expect("state");
        if st.status == proto::SessionStatus::Failed as i32 || start.elapsed() > Duration::from_secs(20) {
            break st;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert_eq!(st.status, proto::SessionStatus::Failed as i32, "{st:?}");
    assert!(st.error.contains("no message from the peer"), "{}", st.error);
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "failed after {:?}",
        start.elapsed()
    );
    // Its run is freed: a window sent now is refused with the reason.
    let m = refused_message(q.send_window(w1));
    assert!(m.contains("ended") && m.contains("failed"), "{m}");
}

/// The transports carry the same messages: the same two-way run (2 s of the reflecting box at
/// dp 0.025 m) over gRPC and over zenoh gives bit-identical stub gauges, and SPH takes the same
/// steps.
#[test]
fn grpc_and_zenoh_windows_give_identical_runs() {
    use surfzone_oceanwave::coupler::{CoupleOptions, run_coupled};
    use surfzone_oceanwave::flume::FlumeConfig;
    let srv = server("coupling-transports");
    let srv_dir = surfzone_tests::scratch("coupling-transports-record");
    let run = |zenoh: Option<String>| {
        let record = zenoh.is_none().then(|| srv_dir.join("windows.pbs"));
        let opts = CoupleOptions {
            url: srv.url(),
            zenoh,
            scene_xml: scene(),
            name: "t".into(),
            two_way: true,
            duration: 2.0,
            window: 0.05,
            substeps: 5,
            tick: 1e-6,
            rho0: Some(1000.0),
            swl: Some(box_swl(DP, DEPTH)),
            feedback_xi: (1..16).map(|i| 0.05 * i as f64).collect(),
            timeout: Duration::from_secs(60),
            session_timeout: Duration::from_secs(30),
            record,
            implicit: None,
        };
        // The wave made next to the interface and ramped in over half a period, so that it is
        // in the box within the 2 s.
        let mut cfg = FlumeConfig::standard(9.81, DEPTH, 0.02, 1.3);
        cfg.generation = 1.0;
        cfg.free = 0.1;
        cfg.ramp_periods = 0.5;
        cfg.gauges.truncate(1);
        cfg.gauges[0].1 = -0.05;
        run_coupled(&opts, cfg).expect("coupled run")
    };
    let a = run(None);
    let b = run(srv.zenoh.clone());
    assert_eq!(a.timings.len(), 40);
    assert_eq!(a.timings.len(), b.timings.len());
    let steps = |r: &surfzone_oceanwave::coupler::CoupledRun| r.timings.iter().map(|t| t.sph_steps).sum::<u64>();
    assert_eq!(steps(&a), steps(&b));
    for (ga, gb) in a.flume.gauges.iter().zip(&b.flume.gauges) {
        assert_eq!(ga.eta, gb.eta, "gauge {}", ga.name);
    }
    // The feedback reached the stub: its footprint moved.
    let last = a.last_output.as_ref().expect("output");
    let fb = last.feedback[0].eta.clone();
    assert!(fb.iter().any(|e| e.abs() > 1e-4), "{fb:?}");
    // The replay participant plays the recorded wave side again: SPH answers the same,
    // bit for bit.
    let rec = surfzone_client::replay::Recording::read(&srv_dir.join("windows.pbs")).expect("recording");
    assert_eq!(rec.windows.len(), 40);
    let again = surfzone_client::replay::replay(&srv.url(), &scene(), &rec, Duration::from_secs(60)).expect("replay");
    assert_eq!(again.len(), 40);
    let replayed = &again[39];
    assert_eq!(replayed.feedback[0].eta, last.feedback[0].eta);
    assert_eq!(replayed.feedback[0].u_surface, last.feedback[0].u_surface);
    assert_eq!(replayed.sph_steps, last.sph_steps);
    gpu_session_answers_as_the_cpu(&srv.url(), &rec, &again);
}

/// A session on the GPU backend (the scene's `<execution><surfzone><backend value="gpu">`)
/// answers the recording's first 8 windows (0.4 s) as the CPU's session did: the same steps
/// per window within one (the backends' dt differ in the last bits, f32 on the device), and
/// feedback within 1e-5 m in η and 1e-4 m/s in velocity: a thousandth of the wave's amplitude
/// (0.01 m) and about 2e-3 of its orbital velocity (0.06 m/s), far below what SPH resolves, as
/// the backends' particles part by f32 rounding only. Measured on lavapipe: the
/// same steps in every window, η within 5.4e-8 m, u and w within 2.1e-6 m/s.
fn gpu_session_answers_as_the_cpu(url: &str, rec: &surfzone_client::replay::Recording, cpu: &[proto::WindowOutput]) {
    let xml = scene().replace(
        "<execution>",
        "<execution>\n        <surfzone>\n            <backend value=\"gpu\" />\n        </surfzone>",
    );
    assert_ne!(xml, scene());
    let parsed = surfzone_engine::Scene::from_xml(&xml, "gpu.xml").expect("scene");
    if surfzone_tests::gpu_or_skip(&parsed).is_none() {
        return;
    }
    let first = surfzone_client::replay::Recording {
        handshake: rec.handshake.clone(),
        windows: rec.windows[..8].to_vec(),
    };
    let gpu = surfzone_client::replay::replay(url, &xml, &first, Duration::from_secs(120)).expect("GPU replay");
    assert_eq!(gpu.len(), 8);
    for (k, (g, c)) in gpu.iter().zip(cpu).enumerate() {
        assert!(
            g.sph_steps.abs_diff(c.sph_steps) <= 1,
            "window {k}: steps {} vs {}",
            g.sph_steps,
            c.sph_steps
        );
        let (fg, fc) = (&g.feedback[0], &c.feedback[0]);
        let gap = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        let (de, du, dw) = (
            gap(&fg.eta, &fc.eta),
            gap(&fg.u_surface, &fc.u_surface),
            gap(&fg.w_surface, &fc.w_surface),
        );
        let emax = fc.eta.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        println!(
            "window {k}: steps {} / {}, feedback gaps eta {de:.2e} m (largest {emax:.2e}), u {du:.2e}, w {dw:.2e} m/s",
            g.sph_steps, c.sph_steps
        );
        assert!(de <= 1e-5 && du <= 1e-4 && dw <= 1e-4, "window {k}: {de} {du} {dw}");
    }
}

/// Samples pushing a uniform inflow `u` through the zone over `span`.
fn pushing(p: &Participant, (t0, t1): (i64, i64), u: f64) -> Vec<proto::ZoneSample> {
    let z = &p.zones()[0];
    let nu = z.velocity_xi.len().max(1) * z.section.len().max(1) * z.z.len();
    [t0, t1]
        .iter()
        .map(|&tick| proto::ZoneSample {
            tick,
            eta: vec![0.0; z.eta_xi.len()],
            u: vec![u; nu],
            w: vec![0.0; nu],
        })
        .collect()
}

/// The window's answer with every float as its exact bits (Debug prints the shortest
/// round-trip form; NaN compares equal to NaN).
fn exact(o: &proto::WindowOutput) -> String {
    format!(
        "{:?} {:?} {:?} {} {}",
        o.feedback, o.gauges, o.diagnostics, o.sph_steps, o.end_tick
    )
}

#[test]
fn an_iterated_window_runs_again_from_its_checkpoint_bit_for_bit() {
    let dir = surfzone_tests::scratch("coupling-implicit");
    let srv = start(ServeOptions::loopback(dir.clone(), 1).expect("options")).expect("server starts");
    let open = |name: &str| {
        let mut p = Participant::connect(&srv.url(), Duration::from_secs(60)).expect("connect");
        let o = p
            .open_session(&scene(), vec![], name, Duration::from_secs(30))
            .expect("open");
        handshake(&mut p, constants(&o)).expect("handshake");
        p
    };
    // Implicit: window 0 kept at its start and run with u = 0.02, then again with 0.05 and
    // 0.04 m/s; window 1 accepts the last iteration.
    let mut a = open("implicit");
    let span0 = a.window_span();
    a.write_zone(0, pushing(&a, span0, 0.02));
    let first = a.advance_checkpointed().expect("window 0, iteration 0");
    a.write_zone(0, pushing(&a, span0, 0.05));
    let second = a.iterate().expect("iteration 1");
    assert_eq!((second.window, second.iteration), (0, 1));
    assert_ne!(exact(&first), exact(&second), "other samples, another answer");
    a.write_zone(0, pushing(&a, span0, 0.04));
    let last = a.iterate().expect("iteration 2");
    assert_eq!(a.last_span(), Some(span0));
    // A re-send of iteration 2 is answered from the record, not run a fourth time.
    a.reconnect().expect("reconnect");
    let again = a.resend().expect("re-sent iteration 2");
    assert!(again.replayed && again.iteration == 2);
    assert_eq!(exact(&again), exact(&last));
    // An iteration out of turn, and a new window claiming an iteration, are refused.
    let mut skip = window(&a, 0);
    skip.iteration = 4;
    skip.zones[0].samples = pushing(&a, span0, 0.04);
    let m = refused_message(a.send_window(skip));
    assert!(m.contains("the next is 3"), "{m}");
    let mut new = window(&a, 1);
    new.iteration = 1;
    let m = refused_message(a.send_window(new));
    assert!(m.contains("window 1 is new"), "{m}");
    let span1 = a.window_span();
    a.write_zone(0, pushing(&a, span1, 0.03));
    let next = a.advance().expect("window 1 accepts iteration 2");
    // Window 1 went without a checkpoint: it cannot be iterated.
    a.write_zone(0, pushing(&a, span1, 0.01));
    let m = refused_message(a.iterate());
    assert!(m.contains("without a checkpoint"), "{m}");

    // Explicit, with the accepted samples only: the same run, bit for bit.
    let mut b = open("explicit");
    b.write_zone(0, pushing(&b, span0, 0.04));
    let b0 = b.advance().expect("window 0");
    b.write_zone(0, pushing(&b, span1, 0.03));
    let b1 = b.advance().expect("window 1");
    assert_eq!(exact(&last), exact(&b0));
    assert_eq!(exact(&next), exact(&b1));
    assert!(
        b1.feedback[0].u_surface.iter().any(|u| u.abs() > 1e-4),
        "the inflow moved SPH's surface: {:?}",
        b1.feedback[0].u_surface
    );
    let (sa, sb) = (a.session().to_string(), b.session().to_string());
    a.finalize().expect("close a");
    b.finalize().expect("close b");
    // The gauges' records keep the accepted iterations only: the two sessions' CSVs are equal.
    let csvs = |s: &str| -> Vec<(String, String)> {
        let d = dir.join("sessions").join(s);
        let mut v: Vec<(String, String)> = std::fs::read_dir(&d)
            .expect("session folder")
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "csv"))
            .map(|p| {
                let name = p
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                (name, std::fs::read_to_string(&p).expect("csv"))
            })
            .collect();
        v.sort();
        v
    };
    let (ca, cb) = (csvs(&sa), csvs(&sb));
    assert!(!ca.is_empty(), "the sessions wrote their gauges");
    assert_eq!(ca, cb);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("sessions").join(&sa).join("summary.json")).expect("summary"),
    )
    .expect("json");
    assert_eq!(
        (summary["windows"].as_u64(), summary["iterations"].as_u64()),
        (Some(2), Some(2))
    );
}

#[test]
fn a_server_stops_within_its_grace_while_a_peer_holds_its_stream_open() {
    let srv = server("coupling-grace");
    let mut p = Participant::connect(&srv.url(), Duration::from_secs(10)).expect("connect");
    let open = p
        .open_session(&scene(), vec![], "grace", Duration::from_secs(30))
        .expect("open");
    handshake(&mut p, constants(&open)).expect("handshake");
    p.write_zone(0, still(&p));
    p.advance().expect("a window: the exchange stream is open");
    // The peer keeps its stream; the stop waits the grace (2 s for a loopback server), not
    // for the peer.
    let t = std::time::Instant::now();
    srv.stop().expect("stop");
    let took = t.elapsed();
    assert!(took < Duration::from_secs(2 + 5), "the stop took {took:?}");
    p.write_zone(0, still(&p));
    assert!(p.advance().is_err(), "the server is gone");
}
