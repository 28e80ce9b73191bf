//! SimSpark's framing: a 4-byte big-endian length, then that many bytes of payload (§1.2).
//!
//! [`FrameCodec`] is a tokio-util `Decoder`/`Encoder` pair. A frame may arrive split over many
//! reads and many frames may arrive in one read. The length is checked against the configured
//! maximum before any buffer grows, so no length field can make the reader allocate.

use bytes::{Buf, BufMut, Bytes, BytesMut};
use tokio_util::codec::{Decoder, Encoder};

/// Size of the length prefix in bytes.
pub const PREFIX_LEN: usize = 4;

/// The default largest payload accepted: 1 MiB. A full 22-robot monitor state is about 160 KB.
pub const DEFAULT_MAX_FRAME_LEN: usize = 1 << 20;

/// A framing error.
#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    /// The length prefix announces more than the configured maximum.
    #[error("frame of {len} bytes exceeds the maximum of {max} bytes")]
    TooLong {
        /// The announced payload length.
        len: usize,
        /// The configured maximum.
        max: usize,
    },
    /// The stream ended inside a frame.
    #[error("stream ended inside a frame: {have} of {need} bytes received")]
    Truncated {
        /// Bytes of the frame (prefix included) that arrived.
        have: usize,
        /// Bytes the frame needs (prefix included), or 4 if the prefix itself is cut.
        need: usize,
    },
    /// The underlying stream failed.
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
}

/// Length-prefixed framing with a maximum payload length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameCodec {
    max_frame_len: usize,
}

impl Default for FrameCodec {
    fn default() -> Self {
        Self::new(DEFAULT_MAX_FRAME_LEN)
    }
}

impl FrameCodec {
    /// A codec that refuses payloads longer than `max_frame_len` bytes.
    pub fn new(max_frame_len: usize) -> Self {
        Self {
            max_frame_len: max_frame_len.min(u32::MAX as usize),
        }
    }

    /// The largest payload this codec accepts.
    pub fn max_frame_len(&self) -> usize {
        self.max_frame_len
    }

    fn announced_len(src: &BytesMut) -> Option<usize> {
        let prefix: [u8; PREFIX_LEN] = src.get(..PREFIX_LEN)?.try_into().ok()?;
        Some(u32::from_be_bytes(prefix) as usize)
    }
}

impl Decoder for FrameCodec {
    type Item = Bytes;
    type Error = FrameError;

    fn decode(&mut self, src: &mut BytesMut) -> Result<Option<Bytes>, FrameError> {
        let Some(len) = Self::announced_len(src) else {
            return Ok(None);
        };
        if len > self.max_frame_len {
            return Err(FrameError::TooLong {
                len,
                max: self.max_frame_len,
            });
        }
        let need = PREFIX_LEN + len;
        if src.len() < need {
            // The length is trusted only now that it passed the check above.
            src.reserve(need - src.len());
            return Ok(None);
        }
        src.advance(PREFIX_LEN);
        Ok(Some(src.split_to(len).freeze()))
    }

    fn decode_eof(&mut self, src: &mut BytesMut) -> Result<Option<Bytes>, FrameError> {
        match self.decode(src)? {
            Some(frame) => Ok(Some(frame)),
            None if src.is_empty() => Ok(None),
            None => {
                let need = Self::announced_len(src).map_or(PREFIX_LEN, |len| PREFIX_LEN + len);
                let have = src.len();
                src.clear();
                Err(FrameError::Truncated { have, need })
            }
        }
    }
}

impl<T: AsRef<[u8]>> Encoder<T> for FrameCodec {
    type Error = FrameError;

    fn encode(&mut self, item: T, dst: &mut BytesMut) -> Result<(), FrameError> {
        let payload = item.as_ref();
        if payload.len() > self.max_frame_len {
            return Err(FrameError::TooLong {
                len: payload.len(),
                max: self.max_frame_len,
            });
        }
        dst.reserve(PREFIX_LEN + payload.len());
        dst.put_u32(payload.len() as u32);
        dst.put_slice(payload);
        Ok(())
    }
}

/// Frames one payload into a new buffer (for callers outside a tokio codec pipeline).
pub fn frame(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(PREFIX_LEN + payload.len());
    out.extend_from_slice(&(payload.len() as u32).to_be_bytes());
    out.extend_from_slice(payload);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode_all(codec: &mut FrameCodec, buf: &mut BytesMut) -> Vec<Bytes> {
        let mut frames = Vec::new();
        while let Some(f) = codec.decode(buf).unwrap() {
            frames.push(f);
        }
        frames
    }

    #[test]
    fn many_frames_in_one_read_and_one_frame_over_many() {
        let mut wire = Vec::new();
        for p in [&b"(syn)"[..], b"", b"(he1 1.00)(syn)"] {
            wire.extend(frame(p));
        }
        let mut codec = FrameCodec::default();
        let mut buf = BytesMut::from(&wire[..]);
        let frames = decode_all(&mut codec, &mut buf);
        assert_eq!(frames, [&b"(syn)"[..], b"", b"(he1 1.00)(syn)"]);

        let mut buf = BytesMut::new();
        let mut got = Vec::new();
        for byte in &wire {
            buf.put_u8(*byte);
            got.extend(decode_all(&mut codec, &mut buf));
        }
        assert_eq!(got, frames);
    }

    #[test]
    fn oversized_prefix_is_refused_before_allocating() {
        let mut codec = FrameCodec::new(16);
        let mut buf = BytesMut::from(&[0xff, 0xff, 0xff, 0xff, b'('][..]);
        let capacity = buf.capacity();
        match codec.decode(&mut buf) {
            Err(FrameError::TooLong { len, max }) => {
                assert_eq!((len, max), (u32::MAX as usize, 16));
            }
            other => panic!("expected TooLong, got {other:?}"),
        }
        assert_eq!(buf.capacity(), capacity);
        assert!(matches!(
            codec.encode(&[0u8; 17][..], &mut BytesMut::new()),
            Err(FrameError::TooLong { len: 17, max: 16 })
        ));
    }

    #[test]
    fn truncated_frames_are_reported_at_eof() {
        let mut codec = FrameCodec::default();
        let mut buf = BytesMut::from(&frame(b"(syn)")[..7]);
        assert!(codec.decode(&mut buf).unwrap().is_none());
        match codec.decode_eof(&mut buf) {
            Err(FrameError::Truncated { have: 7, need: 9 }) => {}
            other => panic!("expected Truncated, got {other:?}"),
        }
        let mut buf = BytesMut::from(&[0u8, 0][..]);
        assert!(matches!(
            codec.decode_eof(&mut buf),
            Err(FrameError::Truncated { have: 2, need: 4 })
        ));
        assert!(codec.decode_eof(&mut BytesMut::new()).unwrap().is_none());
    }

    #[test]
    fn encoder_writes_big_endian_prefix() {
        let mut codec = FrameCodec::default();
        let mut out = BytesMut::new();
        codec.encode("(syn)", &mut out).unwrap();
        assert_eq!(&out[..], b"\0\0\0\x05(syn)");
    }
}
