//! A client's bounded send queue with a write-through fast path.
//!
//! Handing every perception to a tokio writer task costs a wake-up of a network thread
//! (an eventfd write, an `epoll_wait` return and a context switch) per agent per cycle, a
//! large share of the served cycle for one robot. So when nothing is queued for a client the
//! simulation thread offers the framed message to the socket itself with one non-blocking
//! `writev`: the kernel takes it whole (the usual case: a perception is ~1 KB and the socket
//! buffer is empty because the agent answered the previous one), or the rest goes to the queue
//! and the writer task, which waits for the socket to drain. A non-blocking write never waits,
//! so physics still never waits on a socket, and the queue keeps its bound: while anything
//! is queued, new messages join the queue, and a full queue drops whole messages.

use std::collections::VecDeque;
use std::io::{ErrorKind, IoSlice};
use std::sync::{Arc, Mutex, MutexGuard};

use bytes::{BufMut, Bytes, BytesMut};
use tokio::net::tcp::OwnedWriteHalf;
use tokio::sync::{Notify, oneshot};

use super::Delivery;

/// Bytes the writer gathers from its queue into one write.
const WRITE_BATCH: usize = 256 * 1024;

/// The part shared by the simulation (offers) and the writer task (drains).
#[derive(Debug)]
pub struct SendQueue {
    socket: OwnedWriteHalf,
    state: Mutex<State>,
    /// Wakes the writer: something was queued, or the simulation let go of the queue.
    wake: Notify,
    capacity: usize,
}

#[derive(Debug, Default)]
struct State {
    /// Framed messages (or the unwritten tail of one) waiting for the writer.
    queue: VecDeque<Bytes>,
    /// Messages the writer has taken out and is writing; they still count against the bound
    /// and keep the fast path off, so bytes never go out of order.
    writing: usize,
    /// The simulation dropped its end: flush what is queued, then close.
    released: bool,
    /// A write failed: the connection is gone.
    failed: bool,
}

impl SendQueue {
    /// A queue of at most `capacity` messages in front of `socket`.
    pub fn new(socket: OwnedWriteHalf, capacity: usize) -> Arc<SendQueue> {
        Arc::new(SendQueue {
            socket,
            state: Mutex::new(State::default()),
            wake: Notify::new(),
            capacity: capacity.max(1),
        })
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // Nothing panics while holding the lock; if something did, the data is still valid.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Offers one whole message (unframed) without waiting.
    pub fn offer(&self, message: &[u8]) -> Delivery {
        // Perceptions are far below 4 GiB; the sim never builds a larger message.
        let header = u32::try_from(message.len())
            .unwrap_or(u32::MAX)
            .to_be_bytes();
        let mut state = self.lock();
        if state.failed {
            return Delivery::Closed;
        }
        if state.queue.is_empty() && state.writing == 0 {
            let total = header.len() + message.len();
            let written = match self
                .socket
                .try_write_vectored(&[IoSlice::new(&header), IoSlice::new(message)])
            {
                Ok(n) => n,
                Err(e) if e.kind() == ErrorKind::WouldBlock => 0,
                Err(_) => {
                    state.failed = true;
                    drop(state);
                    self.wake.notify_one();
                    return Delivery::Closed;
                }
            };
            if written == total {
                return Delivery::Queued;
            }
            // Part of the frame is out: the rest must follow, so it is queued whatever the bound.
            state.queue.push_back(tail(&header, message, written));
        } else if state.queue.len() + state.writing >= self.capacity {
            return Delivery::Dropped;
        } else {
            state.queue.push_back(tail(&header, message, 0));
        }
        drop(state);
        self.wake.notify_one();
        Delivery::Queued
    }

    /// Whether an offer now would be dropped: the bound is reached (a message being
    /// formatted for this client would be wasted work).
    pub fn is_full(&self) -> bool {
        let state = self.lock();
        !state.failed && state.queue.len() + state.writing >= self.capacity
    }

    /// The simulation is done with this client: flush what is queued, then close.
    pub fn release(&self) {
        self.lock().released = true;
        self.wake.notify_one();
    }
}

/// The frame `header ++ message` from byte `from` on.
fn tail(header: &[u8; 4], message: &[u8], from: usize) -> Bytes {
    let mut b = BytesMut::with_capacity(header.len() + message.len() - from);
    if from < header.len() {
        b.put_slice(&header[from..]);
        b.put_slice(message);
    } else {
        b.put_slice(&message[from - header.len()..]);
    }
    b.freeze()
}

/// Drains the queue into the socket until the simulation releases it or a write fails;
/// then tells the reader to end too.
pub async fn write_loop(q: Arc<SendQueue>, stop: oneshot::Sender<()>) {
    let mut buf = BytesMut::with_capacity(8 * 1024);
    loop {
        let notified = q.wake.notified();
        let (taken, released) = {
            let mut state = q.lock();
            if state.failed {
                break;
            }
            let mut taken = 0;
            while buf.len() < WRITE_BATCH {
                let Some(m) = state.queue.pop_front() else {
                    break;
                };
                buf.put_slice(&m);
                taken += 1;
            }
            state.writing = taken;
            (taken, state.released)
        };
        if taken == 0 {
            if released {
                break;
            }
            notified.await;
            continue;
        }
        if write_all(&q.socket, &buf).await.is_err() {
            q.lock().failed = true;
            break;
        }
        buf.clear();
        q.lock().writing = 0;
    }
    // The simulation released the queue (it closed us) or the peer is gone: end the reader.
    let _ = stop.send(());
}

async fn write_all(socket: &OwnedWriteHalf, mut data: &[u8]) -> std::io::Result<()> {
    while !data.is_empty() {
        socket.writable().await?;
        match socket.try_write(data) {
            Ok(0) => return Err(ErrorKind::WriteZero.into()),
            Ok(n) => data = &data[n..],
            Err(e) if e.kind() == ErrorKind::WouldBlock => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use tokio::io::AsyncReadExt;
    use tokio::net::{TcpListener, TcpStream};

    const LEN: usize = 64 * 1024;

    /// A reader that does not read: the socket buffers fill, the queue fills, later messages
    /// are dropped whole; once the reader reads, every frame it gets is whole, in order, and
    /// exactly the ones that were accepted, and releasing the queue flushes it and then closes.
    #[tokio::test(flavor = "multi_thread", worker_threads = 1)]
    async fn full_queue_drops_whole_messages_and_release_flushes() {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let mut client = TcpStream::connect(listener.local_addr().unwrap())
            .await
            .unwrap();
        let (server, _) = listener.accept().await.unwrap();
        let (_rd, wr) = server.into_split();
        let q = SendQueue::new(wr, 4);
        let (stop_tx, stop_rx) = oneshot::channel();
        tokio::spawn(write_loop(Arc::clone(&q), stop_tx));
        let mut accepted = Vec::new();
        for i in 0..200u32 {
            let mut m = vec![b'x'; LEN];
            m[..4].copy_from_slice(&i.to_be_bytes());
            let full = q.is_full();
            match q.offer(&m) {
                Delivery::Queued => accepted.push(i),
                Delivery::Dropped => assert!(full, "dropped only when full"),
                Delivery::Closed => panic!("closed"),
            }
        }
        assert!(q.is_full());
        assert!(accepted.len() < 200, "nothing was dropped");
        q.release();
        drop(q);
        let mut got = Vec::new();
        let mut data = Vec::new();
        client.read_to_end(&mut data).await.unwrap();
        let mut rest = &data[..];
        while !rest.is_empty() {
            let len = u32::from_be_bytes(rest[..4].try_into().unwrap()) as usize;
            assert_eq!(len, LEN);
            let payload = &rest[4..4 + len];
            got.push(u32::from_be_bytes(payload[..4].try_into().unwrap()));
            assert!(payload[4..].iter().all(|&b| b == b'x'));
            rest = &rest[4 + len..];
        }
        assert_eq!(got, accepted);
        assert!(stop_rx.await.is_ok());
    }

    /// A peer that went away: an offer reports the connection closed (at the latest once the
    /// kernel has seen the reset) and the reader is told to stop.
    #[tokio::test(flavor = "multi_thread", worker_threads = 1)]
    async fn gone_peer_closes() {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let client = TcpStream::connect(listener.local_addr().unwrap())
            .await
            .unwrap();
        let (server, _) = listener.accept().await.unwrap();
        let (_rd, wr) = server.into_split();
        drop(client);
        let q = SendQueue::new(wr, 4);
        let (stop_tx, stop_rx) = oneshot::channel();
        tokio::spawn(write_loop(Arc::clone(&q), stop_tx));
        let mut closed = false;
        for _ in 0..1000 {
            if q.offer(b"(time (now 0.02))") == Delivery::Closed {
                closed = true;
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(1)).await;
        }
        assert!(closed);
        assert!(stop_rx.await.is_ok());
    }
}
