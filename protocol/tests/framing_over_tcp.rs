//! The frame codec over a real loopback socket: frames split over many writes, many frames in
//! one write, an oversized length prefix and a stream cut inside a frame.

use futures::StreamExt;
use spark_protocol::codec::{FrameCodec, FrameError, frame};
use tokio::io::AsyncWriteExt;
use tokio::net::{TcpListener, TcpStream};
use tokio_util::codec::FramedRead;

async fn pair() -> (TcpStream, FramedRead<TcpStream, FrameCodec>) {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let client = TcpStream::connect(addr).await.unwrap();
    let (server, _) = listener.accept().await.unwrap();
    client.set_nodelay(true).unwrap();
    (client, FramedRead::new(server, FrameCodec::new(1024)))
}

#[tokio::test]
async fn split_and_batched_frames_arrive_whole_and_in_order() {
    let (mut client, mut frames) = pair().await;
    let writer = tokio::spawn(async move {
        // One frame a byte at a time, with the peer reading in between.
        for b in frame(b"(scene rsg/agent/nao/nao.rsg)") {
            client.write_all(&[b]).await.unwrap();
            client.flush().await.unwrap();
            tokio::task::yield_now().await;
        }
        // Fifty frames in one write.
        let mut batch = Vec::new();
        for i in 0..50 {
            batch.extend(frame(format!("(he1 {i})(syn)").as_bytes()));
        }
        client.write_all(&batch).await.unwrap();
        client.shutdown().await.unwrap();
    });
    let first = frames.next().await.unwrap().unwrap();
    assert_eq!(&first[..], b"(scene rsg/agent/nao/nao.rsg)");
    for i in 0..50 {
        let f = frames.next().await.unwrap().unwrap();
        assert_eq!(f, format!("(he1 {i})(syn)").as_bytes());
    }
    assert!(frames.next().await.is_none(), "clean end of stream");
    writer.await.unwrap();
}

#[tokio::test]
async fn oversized_prefix_is_a_typed_error() {
    let (mut client, mut frames) = pair().await;
    client
        .write_all(&[0x7f, 0xff, 0xff, 0xff, b'('])
        .await
        .unwrap();
    match frames.next().await {
        Some(Err(FrameError::TooLong { len, max })) => assert_eq!((len, max), (0x7fff_ffff, 1024)),
        other => panic!("expected TooLong, got {other:?}"),
    }
}

#[tokio::test]
async fn a_stream_cut_inside_a_frame_is_reported_as_truncated() {
    let (mut client, mut frames) = pair().await;
    let bytes = frame(b"(syn)(syn)");
    client.write_all(&frame(b"(syn)")).await.unwrap();
    client.write_all(&bytes[..8]).await.unwrap();
    client.shutdown().await.unwrap();
    assert_eq!(&frames.next().await.unwrap().unwrap()[..], b"(syn)");
    match frames.next().await {
        Some(Err(FrameError::Truncated { have: 8, need: 14 })) => {}
        other => panic!("expected Truncated, got {other:?}"),
    }
}
