//! Standing spawn via the wire: holding zero joint velocities every robot type stays up for
//! 10 s of simulated time; a robot whose legs are driven to a fall does fall.

use spark_e2e::{Client, Server, mypos, myquat, tilt_deg};

/// Connects one agent per scene and inits it; returns the clients after their first
/// perception following init.
fn team(server: &Server, scenes: &[String]) -> Vec<Client> {
    let mut clients = Vec::new();
    for (i, scene) in scenes.iter().enumerate() {
        let mut c = server.agent();
        c.send(&format!("(scene {scene})"));
        // Everyone already in must answer while the newcomer is built.
        std::thread::sleep(std::time::Duration::from_millis(50));
        for o in &mut clients {
            let o: &mut Client = o;
            o.send("(syn)");
        }
        for o in &mut clients {
            let o: &mut Client = o;
            o.recv();
        }
        c.recv();
        c.send(&format!("(init (unum {})(teamname Stand))(syn)", i + 1));
        for o in &mut clients {
            let o: &mut Client = o;
            o.send("(syn)");
        }
        for o in &mut clients {
            let o: &mut Client = o;
            o.recv();
        }
        c.recv();
        clients.push(c);
    }
    clients
}

#[test]
fn every_type_stands_for_ten_seconds() {
    let server = Server::start(&["--train", "--ground-truth"]);
    // In type order: each robot is stepped once where it was built before init moves it,
    // which once left its colliders behind and tipped it (fixed in the world's placement).
    let scenes: Vec<String> = (0..5)
        .map(|t| format!("rsg/agent/nao/nao_hetero.rsg {t}"))
        .collect();
    let mut clients = team(&server, &scenes);
    let mut start = vec![None; clients.len()];
    for cycle in 0..500 {
        for c in &mut clients {
            c.send("(syn)");
        }
        for (i, c) in clients.iter_mut().enumerate() {
            let p = c.recv();
            let z = mypos(&p).expect("mypos")[2];
            let tilt = tilt_deg(myquat(&p).expect("myquat"));
            let z0 = *start[i].get_or_insert(z);
            if std::env::var_os("STAND_DEBUG").is_some() && cycle < 5 {
                eprintln!("type {i} cycle {cycle}: {:?} tilt {tilt:.2}", mypos(&p));
            }
            assert!(
                (z - z0).abs() < 0.01 && tilt < 5.0,
                "robot {i} at cycle {cycle}: torso z {z} (start {z0}), tilt {tilt}°"
            );
        }
    }
}

#[test]
fn driven_legs_fall() {
    let server = Server::start(&["--train", "--ground-truth"]);
    let mut c = team(&server, &["rsg/agent/nao/nao.rsg".to_string()]).remove(0);
    let mut lowest = f64::MAX;
    for cycle in 0..250 {
        // Both hip pitches driven hard for 0.6 s (as SimSpark's topple trajectory, harder).
        if cycle < 30 {
            c.send("(lle3 4)(rle3 4)(lle4 -4)(rle4 -4)(syn)");
        } else {
            c.send("(lle3 0)(rle3 0)(lle4 0)(rle4 0)(syn)");
        }
        let p = c.recv();
        lowest = lowest.min(mypos(&p).expect("mypos")[2]);
    }
    assert!(lowest < 0.2, "robot did not fall: lowest torso z {lowest}");
}
