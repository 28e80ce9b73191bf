//! A blocking, framed TCP connection: SimSpark's 4-byte big-endian length prefix over a
//! `std::net::TcpStream`, framed by the protocol crate's [`FrameCodec`].
//!
//! The agent's loop is strictly request/response (commands, `(syn)`, one perception), so a
//! blocking socket with a read deadline is both simpler and faster than an async runtime.

use std::io::{Read as _, Write as _};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

use bytes::{Bytes, BytesMut};
use spark_protocol::codec::FrameCodec;
use tokio_util::codec::{Decoder as _, Encoder as _};

use super::ClientError;

/// Largest frame accepted from the server (a full monitor state is a few hundred kB).
const MAX_FRAME: usize = 16 << 20;

/// One framed connection.
#[derive(Debug)]
pub struct Wire {
    stream: TcpStream,
    codec: FrameCodec,
    inbox: BytesMut,
    outbox: BytesMut,
    peer: SocketAddr,
}

impl Wire {
    /// Connects, with a deadline for the connection and for every later read.
    pub fn connect(addr: impl ToSocketAddrs, timeout: Duration) -> Result<Wire, ClientError> {
        let mut last = None;
        for a in addr.to_socket_addrs().map_err(ClientError::Io)? {
            match TcpStream::connect_timeout(&a, timeout) {
                Ok(stream) => return Wire::from_stream(stream, timeout),
                Err(e) => last = Some(e),
            }
        }
        Err(ClientError::Io(last.unwrap_or_else(|| {
            std::io::Error::new(std::io::ErrorKind::NotFound, "no address to connect to")
        })))
    }

    fn from_stream(stream: TcpStream, timeout: Duration) -> Result<Wire, ClientError> {
        stream.set_nodelay(true).map_err(ClientError::Io)?;
        stream
            .set_read_timeout(Some(timeout))
            .map_err(ClientError::Io)?;
        stream
            .set_write_timeout(Some(timeout))
            .map_err(ClientError::Io)?;
        let peer = stream.peer_addr().map_err(ClientError::Io)?;
        Ok(Wire {
            stream,
            codec: FrameCodec::new(MAX_FRAME),
            inbox: BytesMut::with_capacity(8192),
            outbox: BytesMut::with_capacity(1024),
            peer,
        })
    }

    /// The server's address.
    pub fn peer(&self) -> SocketAddr {
        self.peer
    }

    /// Sends one message (framed) in one write.
    pub fn send(&mut self, payload: &[u8]) -> Result<(), ClientError> {
        self.outbox.clear();
        self.codec
            .encode(payload, &mut self.outbox)
            .map_err(ClientError::Frame)?;
        self.stream
            .write_all(&self.outbox)
            .map_err(ClientError::from_io)
    }

    /// Receives the next message, waiting at most the read deadline.
    pub fn recv(&mut self) -> Result<Bytes, ClientError> {
        loop {
            if let Some(frame) = self
                .codec
                .decode(&mut self.inbox)
                .map_err(ClientError::Frame)?
            {
                return Ok(frame);
            }
            self.fill()?;
        }
    }

    /// Receives the next message if one arrives within `limit` (shorter than the deadline);
    /// `None` when none did.
    pub fn recv_within(&mut self, limit: Duration) -> Result<Option<Bytes>, ClientError> {
        let normal = self.stream.read_timeout().map_err(ClientError::Io)?;
        let until = std::time::Instant::now() + limit;
        let result = loop {
            match self.codec.decode(&mut self.inbox) {
                Ok(Some(frame)) => break Ok(Some(frame)),
                Ok(None) => {}
                Err(e) => break Err(ClientError::Frame(e)),
            }
            let left = until.saturating_duration_since(std::time::Instant::now());
            if left.is_zero() {
                break Ok(None);
            }
            if let Err(e) = self.stream.set_read_timeout(Some(left)) {
                break Err(ClientError::Io(e));
            }
            match self.fill() {
                Ok(()) => {}
                Err(ClientError::Timeout) => break Ok(None),
                Err(e) => break Err(e),
            }
        };
        self.stream
            .set_read_timeout(normal)
            .map_err(ClientError::Io)?;
        result
    }

    /// Reads what the socket has into the buffer (blocking up to the deadline).
    fn fill(&mut self) -> Result<(), ClientError> {
        let start = self.inbox.len();
        self.inbox.resize(start + 64 * 1024, 0);
        let n = self.stream.read(&mut self.inbox[start..]);
        match n {
            Ok(0) => {
                self.inbox.truncate(start);
                Err(ClientError::Closed)
            }
            Ok(n) => {
                self.inbox.truncate(start + n);
                Ok(())
            }
            Err(e) => {
                self.inbox.truncate(start);
                Err(ClientError::from_io(e))
            }
        }
    }

    /// Throws away everything the server has sent so far without waiting (for the monitor
    /// stream, which a trainer connection does not need).
    pub fn discard_pending(&mut self) -> Result<(), ClientError> {
        self.stream.set_nonblocking(true).map_err(ClientError::Io)?;
        let mut buf = [0u8; 64 * 1024];
        let result = loop {
            match self.stream.read(&mut buf) {
                Ok(0) => break Err(ClientError::Closed),
                Ok(_) => continue,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break Ok(()),
                Err(e) => break Err(ClientError::Io(e)),
            }
        };
        self.inbox.clear();
        self.stream
            .set_nonblocking(false)
            .map_err(ClientError::Io)?;
        result
    }
}
