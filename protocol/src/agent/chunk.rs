//! Short pieces of a percept assembled on the stack and appended to the output in one copy.
//!
//! Appending to a `Vec` costs a capacity check and a length update in memory for every part;
//! a hinge joint or a seen object has half a dozen parts. A [`Chunk`] keeps its length in a
//! register, takes every part as one 8-byte store and goes out with one copy of fixed size.
//! Its users only build pieces whose parts all fit a word (short names, `%.2f` numbers below
//! 1000) and that are known to fit the chunk; anything else takes the general writers.

/// Up to [`Chunk::CAPACITY`] bytes on their way to the output.
pub(super) struct Chunk {
    buf: [u8; Chunk::SIZE],
    len: usize,
}

impl Chunk {
    /// The most a piece may hold: a seen line with the space before it.
    pub(super) const CAPACITY: usize = 64;
    /// The buffer: room for a whole word at any length up to the capacity.
    const SIZE: usize = Self::CAPACITY + 8;

    #[inline(always)]
    pub(super) fn new() -> Chunk {
        Chunk {
            buf: [0; Chunk::SIZE],
            len: 0,
        }
    }

    /// Empties the chunk for the next piece (what the buffer held is overwritten or ignored).
    #[inline(always)]
    pub(super) fn clear(&mut self) {
        self.len = 0;
    }

    /// Appends the first `len` bytes (at most 8) of `word`, first byte lowest.
    #[inline(always)]
    pub(super) fn put(&mut self, (word, len): (u64, usize)) {
        // The clamp never bites for the pieces built here (see the module doc); it lets the
        // compiler see that the store is in bounds, so there is no check and no panic path.
        let at = self.len.min(Self::CAPACITY);
        if let Some(slot) = self.buf.get_mut(at..at + 8) {
            slot.copy_from_slice(&word.to_le_bytes());
        }
        self.len = at + len.min(8);
    }

    /// Appends a fixed text of up to 16 bytes.
    #[inline(always)]
    pub(super) fn lit<const N: usize>(&mut self, text: &[u8; N]) {
        if N <= 8 {
            self.put((pack(text), N));
        } else {
            let (head, tail) = text.split_at(8.min(N));
            self.put((pack(head), 8));
            self.put((pack(tail), N - 8));
        }
    }

    /// Appends a name of up to 15 bytes and the ASCII byte `then` (at most 16 bytes); `None`
    /// for a longer or empty name, after which the chunk must be dropped.
    #[inline(always)]
    pub(super) fn put_name(&mut self, name: &str, then: u8) -> Option<()> {
        if let Some(word) = name_then(name, then) {
            self.put(word);
            return Some(());
        }
        // Eight bytes, then the rest from a second load that ends with the name.
        let b = name.as_bytes();
        let rest = b.len().checked_sub(8).filter(|&r| r < 8)?;
        let first = u64::from_le_bytes(*b.first_chunk::<8>()?);
        // Nothing is left of an 8-byte name (a shift by 64 is none).
        let last = u64::from_le_bytes(*b.last_chunk::<8>()?)
            .checked_shr(8 * (8 - rest) as u32)
            .unwrap_or(0);
        self.put((first, 8));
        self.put((last | (u64::from(then) << (8 * rest)), rest + 1));
        Some(())
    }

    /// Appends the piece to `out`.
    #[inline(always)]
    pub(super) fn append_to(&self, out: &mut Vec<u8>) {
        let keep = out.len() + self.len.min(Self::CAPACITY);
        out.extend_from_slice(&self.buf);
        out.truncate(keep);
    }
}

/// Up to 8 bytes as a little-endian word (folded to a constant for a literal).
#[inline(always)]
const fn pack(text: &[u8]) -> u64 {
    let mut word = 0u64;
    let mut i = 0;
    while i < text.len() && i < 8 {
        word |= (text[i] as u64) << (8 * i);
        i += 1;
    }
    word
}

/// A name of up to 7 bytes followed by the ASCII byte `then`, as one word and its length;
/// `None` for a longer or empty name.
#[inline(always)]
pub(super) fn name_then(name: &str, then: u8) -> Option<(u64, usize)> {
    let b = name.as_bytes();
    let len = b.len();
    let word = match len {
        // The first, middle and last byte cover one to three bytes (and may coincide).
        1..=3 => {
            u64::from(b[0])
                | (u64::from(b[len / 2]) << (8 * (len / 2)))
                | (u64::from(b[len - 1]) << (8 * (len - 1)))
        }
        // Two overlapping 4-byte loads cover four to seven bytes.
        4..=7 => {
            let low = b.first_chunk::<4>().map_or(0, |c| u32::from_le_bytes(*c));
            let high = b.last_chunk::<4>().map_or(0, |c| u32::from_le_bytes(*c));
            u64::from(low) | (u64::from(high) << (8 * (len - 4)))
        }
        _ => return None,
    };
    Some((word | (u64::from(then) << (8 * len)), len + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_come_out_in_order() {
        let mut c = Chunk::new();
        c.lit(b"(HJ (n ");
        for name in ["a", "ab", "abc", "abcd", "abcdefg"] {
            c.put(name_then(name, b' ').unwrap());
        }
        let mut out = b"x".to_vec();
        c.append_to(&mut out);
        assert_eq!(out, b"x(HJ (n a ab abc abcd abcdefg ");
        let mut c = Chunk::new();
        for name in ["abcdefgh", "rlowerarm", "abcdefghijklmno"] {
            c.put_name(name, b')').unwrap();
        }
        assert!(c.put_name("abcdefghijklmnop", b')').is_none());
        let mut out = Vec::new();
        c.append_to(&mut out);
        assert_eq!(out, b"abcdefgh)rlowerarm)abcdefghijklmno)");
        assert_eq!(name_then("abcdefgh", b' '), None);
        assert_eq!(name_then("", b' '), None);
    }

    #[test]
    fn the_longest_pieces_fit() {
        use super::super::{HingeJoint, Percept, Perception, Polar, Seen, SeenPlayer, Vision};

        let pol = Polar {
            distance: -999.89,
            horizontal: -999.89,
            vertical: -999.89,
        };
        let seen = vec![
            Seen::Line(pol, pol),
            Seen::Line(pol, pol),
            Seen::Object {
                name: "abcdefg".into(),
                pol,
            },
            Seen::Player(SeenPlayer {
                team: "T".into(),
                id: 1,
                parts: vec![("abcdefg".into(), pol)],
            }),
        ];
        let p = Perception {
            percepts: vec![
                Percept::HingeJoint(HingeJoint {
                    name: "abcdefg".into(),
                    angle: -999.89,
                }),
                Percept::Vision(Vision { items: seen }),
            ],
        };
        let pol = "(pol -999.89 -999.89 -999.89)";
        let expected = format!(
            "(HJ (n abcdefg) (ax -999.89))(See (L {pol} {pol}) (L {pol} {pol}) \
             (abcdefg {pol}) (P (team T) (id 1) (abcdefg {pol})))"
        );
        assert_eq!(p.to_string(), expected);
    }
}
