//! Replay: the same scene and command stream give byte-identical perception streams.

use spark_e2e::Server;

fn run_once() -> Vec<Vec<u8>> {
    let server = Server::start(&["--train"]);
    let mut a = server.agent();
    let mut b = server.agent();
    let mut out = Vec::new();
    // Time starts with the first robot; the second one's scene arrives while the server
    // waits for the first agent's (syn), so both runs build it in the same cycle.
    a.send("(scene rsg/agent/nao/nao_hetero.rsg 1)");
    out.push(a.recv_raw().unwrap());
    b.send("(scene rsg/agent/nao/nao_hetero.rsg 4)");
    std::thread::sleep(std::time::Duration::from_millis(150));
    a.send("(init (unum 3)(teamname Red))(beam -3 1 20)(syn)");
    out.push(a.recv_raw().unwrap());
    out.push(b.recv_raw().unwrap());
    b.send("(init (unum 4)(teamname Blue))(beam -2 0 0)(syn)");
    a.send("(syn)");
    for i in 0..150 {
        let t = f64::from(i) * 0.02;
        out.push(a.recv_raw().unwrap());
        out.push(b.recv_raw().unwrap());
        let v = 2.0 * (3.0 * t).sin();
        a.send(&format!(
            "(he1 {v})(rae1 {v})(lae2 {})(rle3 {})(lle4 {v})(syn)",
            -v,
            v / 2.0
        ));
        b.send(&format!(
            "(he2 {v})(rae3 {})(lle3 {v})(rle5 {})(syn)",
            -v,
            v / 3.0
        ));
    }
    out
}

#[test]
fn same_stream_same_bytes() {
    let first = run_once();
    let second = run_once();
    assert_eq!(first.len(), second.len());
    for (i, (x, y)) in first.iter().zip(&second).enumerate() {
        assert!(
            x == y,
            "perception {i} differs:\n{}\n{}",
            String::from_utf8_lossy(x),
            String::from_utf8_lossy(y)
        );
    }
}
