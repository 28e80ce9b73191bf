//! Arbitrary bytes through the s-expression parser and every typed decoder built on it
//! (perceptions, effector commands, the monitor stream, trainer commands): no panic, errors
//! inside the input, and whatever parses formats to text that parses again to the same value.
#![no_main]

use libfuzzer_sys::fuzz_target;
use spark_protocol::Document;
use spark_protocol::agent::{Command, Perception};
use spark_protocol::monitor::MonitorMessage;
use spark_protocol::trainer;

fuzz_target!(|data: &[u8]| {
    match Document::parse_bytes(data) {
        Ok(doc) => {
            let owned = doc.to_sexps();
            let mut text = String::new();
            spark_protocol::sexp::write_message(&mut text, &owned);
            let again = Document::parse(&text).expect("written s-expressions parse");
            assert_eq!(again.to_sexps(), owned);
        }
        Err(e) => assert!(e.offset <= data.len()),
    }
    if let Ok(p) = Perception::parse(data) {
        let text = p.to_string();
        let again = Perception::parse(text.as_bytes()).expect("formatted perception parses");
        assert_eq!(again.to_string(), text);
    }
    let read = Command::read_message(data);
    if let Some(e) = &read.broken {
        assert!(e.offset <= data.len());
    }
    let commands: Vec<Command> = read
        .commands
        .into_iter()
        .flatten()
        .map(|r| r.command)
        .collect();
    let mut text = String::new();
    Command::write_message(&commands, &mut text);
    let again: Vec<Command> = Command::parse_message(text.as_bytes())
        .expect("formatted commands parse")
        .into_iter()
        .collect::<Result<_, _>>()
        .expect("every formatted command parses");
    // Compared as written: a NaN SimSpark's atof read is not equal to itself.
    let mut text2 = String::new();
    Command::write_message(&again, &mut text2);
    assert_eq!(text2, text);
    if let Ok(m) = MonitorMessage::parse_bytes(data) {
        let mut text = String::new();
        m.write(&mut text);
        let again = MonitorMessage::parse(&text).expect("formatted monitor message parses");
        let mut text2 = String::new();
        again.write(&mut text2);
        assert_eq!(text2, text);
    }
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(commands) = trainer::parse_commands(text) {
            let commands: Vec<_> = commands.into_iter().flatten().collect();
            let mut out = String::new();
            trainer::write_commands(&mut out, &commands);
            let again: Vec<_> = trainer::parse_commands(&out)
                .expect("formatted trainer commands parse")
                .into_iter()
                .collect::<Result<_, _>>()
                .expect("every formatted trainer command parses");
            assert_eq!(again, commands);
        }
    }
});
