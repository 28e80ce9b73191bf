//! The fast perception parser against the general decoder on damaged messages: the benchmark
//! perception with a few bytes replaced, inserted, removed or cut off. Both must give the same
//! perception or the same located error, and nothing may panic.

use spark_protocol::Document;
use spark_protocol::agent::Perception;

#[path = "../benches/common/fixture.rs"]
mod fixture;

#[test]
fn damaged_perceptions_decode_the_same_on_both_paths() {
    let base = fixture::full_perception().to_string();
    let mut state: u64 = 0x1234_5678_9abc_def7;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let alphabet = b" ()\"-.0123456789eE+\t\n\x0bxHJnaxpolLP\xc3\xa9\x80";
    let mut fast_ok = 0;
    // Deterministic; checked with 500 000 rounds when the fast path was written.
    let n = 20_000;
    for _ in 0..n {
        let mut bytes = base.as_bytes().to_vec();
        let edits = 1 + next() % 3;
        for _ in 0..edits {
            let at = (next() as usize) % bytes.len().max(1);
            let b = alphabet[(next() as usize) % alphabet.len()];
            match next() % 4 {
                0 => bytes[at] = b,
                1 => bytes.insert(at, b),
                2 => {
                    bytes.remove(at);
                }
                _ => bytes.truncate(at),
            }
            if bytes.is_empty() {
                break;
            }
        }
        let parsed = Perception::parse(&bytes);
        let general = Document::parse_bytes(&bytes).and_then(|d| Perception::from_document(&d));
        match (&parsed, &general) {
            (Ok(p), Ok(g)) => {
                assert_eq!(
                    format!("{p:?}"),
                    format!("{g:?}"),
                    "{:?}",
                    String::from_utf8_lossy(&bytes)
                );
                fast_ok += 1;
            }
            (Err(a), Err(b)) => assert_eq!(a, b),
            _ => panic!(
                "disagree on {:?}: {parsed:?} vs {general:?}",
                String::from_utf8_lossy(&bytes)
            ),
        }
    }
    // Enough damage lands in numbers and names to leave many messages valid.
    assert!(
        fast_ok > n / 20,
        "only {fast_ok} of {n} damaged messages parsed"
    );
}
