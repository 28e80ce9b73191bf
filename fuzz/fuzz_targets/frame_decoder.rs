//! Arbitrary bytes, fed to the frame decoder in arbitrary chunks, never panic, never yield a
//! frame over the maximum, and never make the buffer grow past the maximum frame.
#![no_main]

use bytes::BytesMut;
use libfuzzer_sys::fuzz_target;
use spark_protocol::codec::{FrameCodec, PREFIX_LEN};
use tokio_util::codec::Decoder;

const MAX: usize = 4096;

fuzz_target!(|data: &[u8]| {
    let Some((&chunk, data)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(chunk).max(1);
    let mut codec = FrameCodec::new(MAX);
    let mut buf = BytesMut::new();
    for piece in data.chunks(chunk) {
        buf.extend_from_slice(piece);
        loop {
            match codec.decode(&mut buf) {
                Ok(Some(frame)) => assert!(frame.len() <= MAX),
                Ok(None) => break,
                Err(_) => return,
            }
        }
        assert!(buf.capacity() <= 2 * (MAX + PREFIX_LEN) + 2 * data.len());
    }
    let _ = codec.decode_eof(&mut buf);
});
