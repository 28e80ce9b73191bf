//! The names a Nao's perception repeats every cycle (joints, sensors, landmarks, body parts),
//! looked up instead of copied: the fast perception parser hands out `SmolStr::new_static`
//! for them, which costs neither a copy nor a UTF-8 check.
//!
//! A name of up to 7 bytes is read as one little-endian word (the key) and found with a
//! multiplicative hash in a 64-slot table. The multiplier was picked so that no two names
//! share a slot; building the table is a `const` evaluation that fails to compile if a change
//! to the list ever makes two collide.

/// Every name looked up; each at most 7 bytes.
const NAMES: [&str; 39] = [
    "hj1", "hj2", "raj1", "raj2", "raj3", "raj4", "laj1", "laj2", "laj3", "laj4", "rlj1", "rlj2",
    "rlj3", "rlj4", "rlj5", "rlj6", "llj1", "llj2", "llj3", "llj4", "llj5", "llj6", "torso", "rf",
    "lf", "rf1", "lf1", "B", "G1L", "G2L", "G1R", "G2R", "F1L", "F2L", "F1R", "F2R", "head",
    "rfoot", "lfoot",
];

const SLOT_BITS: u32 = 6;
const MULTIPLIER: u64 = 0xf145_4cf4_9f82_c17f;
/// The key of an empty slot: no key of at most 7 bytes has its top byte set.
const EMPTY: u64 = u64::MAX;

/// A name's bytes as a little-endian word, the first byte lowest.
const fn key_of(name: &str) -> u64 {
    let bytes = name.as_bytes();
    let mut key = 0u64;
    let mut i = 0;
    while i < bytes.len() {
        key |= (bytes[i] as u64) << (8 * i);
        i += 1;
    }
    key
}

#[inline(always)]
const fn slot_of(key: u64) -> usize {
    (key.wrapping_mul(MULTIPLIER) >> (64 - SLOT_BITS)) as usize
}

static TABLE: [(u64, &str); 1 << SLOT_BITS] = {
    let mut table = [(EMPTY, ""); 1 << SLOT_BITS];
    let mut i = 0;
    while i < NAMES.len() {
        let name = NAMES[i];
        assert!(
            !name.is_empty() && name.len() <= 7,
            "interned names are 1 to 7 bytes"
        );
        let key = key_of(name);
        let slot = slot_of(key);
        assert!(table[slot].0 == EMPTY, "two interned names share a slot");
        table[slot] = (key, name);
        i += 1;
    }
    table
};

/// `0x01` in every byte.
const ONES: u64 = 0x0101_0101_0101_0101;
/// The high bit of every byte.
const HIGHS: u64 = 0x8080_8080_8080_8080;

/// Flags (high bit) the bytes of `word` equal to `b`; the lowest flag is exact (borrows only
/// disturb bytes above a match).
#[inline(always)]
fn flag_bytes(word: u64, b: u8) -> u64 {
    let x = word ^ (u64::from(b) * ONES);
    x.wrapping_sub(ONES) & !x & HIGHS
}

/// Looks up the name at the start of `window` (8 message bytes, the first lowest) that ends
/// at the byte `end` (a space or `)` in SimSpark's layout). Returns the name and its length,
/// or `None` when the bytes before the first `end` are not one of the names.
#[inline(always)]
pub(super) fn lookup(window: u64, end: u8) -> Option<(&'static str, usize)> {
    let len = (flag_bytes(window, end).trailing_zeros() / 8) as usize;
    if len == 0 || len > 7 {
        return None;
    }
    let key = window & ((1u64 << (8 * len)) - 1);
    let (found, name) = TABLE[slot_of(key)];
    (found == key).then_some((name, len))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(text: &str) -> u64 {
        let mut bytes = [0u8; 8];
        bytes.copy_from_slice(&text.as_bytes()[..8]);
        u64::from_le_bytes(bytes)
    }

    #[test]
    fn every_name_is_found_and_nothing_else() {
        for name in NAMES {
            for (rest, end) in [(") (ax 1", b')'), (" (pol 1", b' ')] {
                let text = format!("{name}{rest}");
                assert_eq!(
                    lookup(window(&text), end),
                    Some((name, name.len())),
                    "{text}"
                );
            }
        }
        for (text, end) in [
            ("hj3) (ax", b')'),
            ("hj1x) (a", b')'),
            ("hj1\t) (a", b')'),
            ("Hj1) (ax", b')'),
            ("torsos) ", b')'),
            ("rlowerarm ", b' '),
            ("\0\0\0) (ax", b')'),
            ("(n hj1) ", b')'),
            ("rlj12345", b')'),
            (" hj1) (a", b')'),
            ("hj1 ) (a", b')'),
            ("hj1) (ax", b' '),
        ] {
            assert_eq!(lookup(window(text), end), None, "{text:?}");
        }
    }
}
