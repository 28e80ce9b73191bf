//! Waking the simulation thread once per sync cycle instead of once per agent reply.
//!
//! With the simulation blocked in `recv` on the event channel, every agent's reply woke it
//! (a futex wait and wake and a context switch each), only for it to find that other agents
//! had still not answered: with 22 agents about 15 futex calls per cycle. Now events still go
//! through the channel, but the simulation waits on this doorbell, and a reader rings it for
//! every event except a `(syn)` that leaves other agents' perceptions unanswered.
//!
//! The count: the simulation adds one when it sends a client a perception and that client's
//! `awaiting` flag goes from false to true; the reader takes one when a `(syn)` swaps the flag
//! back (and the outbox does when it is dropped with the flag set). So the count is the number
//! of set flags, and the syn that answers the last awaited perception always rings: either it
//! takes the count to zero, or its flag was already clear. A ring that comes early (a flag
//! cleared after the simulation moved on) only wakes the simulation to check and wait again,
//! and the simulation never waits past its own deadlines (sync timeout, real-time schedule).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// The simulation's wake-up and the count of unanswered perceptions.
#[derive(Debug, Default)]
pub struct Doorbell {
    outstanding: AtomicUsize,
    rung: Mutex<bool>,
    bell: Condvar,
}

impl Doorbell {
    /// A silent doorbell with nothing outstanding.
    pub fn new() -> Arc<Doorbell> {
        Arc::new(Doorbell::default())
    }

    /// Wakes the simulation, or makes its next wait return at once.
    pub fn ring(&self) {
        let mut rung = self.rung.lock().unwrap_or_else(|e| e.into_inner());
        *rung = true;
        self.bell.notify_one();
    }

    /// Waits until rung or `timeout` passed, and clears the ring.
    pub fn wait(&self, timeout: Duration) {
        let rung = self.rung.lock().unwrap_or_else(|e| e.into_inner());
        let (mut rung, _) = self
            .bell
            .wait_timeout_while(rung, timeout, |r| !*r)
            .unwrap_or_else(|e| e.into_inner());
        *rung = false;
    }

    /// A client was sent a perception (its flag was clear and is now set).
    fn expect(&self) {
        self.outstanding.fetch_add(1, Ordering::AcqRel);
    }

    /// A client's flag was cleared; true if no set flag is left.
    fn answered(&self) -> bool {
        self.outstanding
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| n.checked_sub(1))
            .map_or(true, |n| n == 1)
    }
}

/// One client's part: whether it has an unanswered perception, and the shared doorbell.
#[derive(Debug, Clone)]
pub struct SyncFlag {
    awaiting: Arc<AtomicBool>,
    bell: Arc<Doorbell>,
}

impl SyncFlag {
    /// A clear flag ringing `bell`.
    pub fn new(bell: Arc<Doorbell>) -> SyncFlag {
        SyncFlag {
            awaiting: Arc::new(AtomicBool::new(false)),
            bell,
        }
    }

    /// The simulation sent this client a perception.
    pub fn sent(&self) {
        // Only the simulation sets the flag, so load-then-store does not race with itself;
        // counting before setting keeps the count from ever being below the set flags.
        if !self.awaiting.load(Ordering::Acquire) {
            self.bell.expect();
            self.awaiting.store(true, Ordering::Release);
        }
    }

    /// The reader passed on an event (`syn`: it holds a `(syn)`); rings unless it answered a
    /// perception while others are still unanswered.
    pub fn passed_on(&self, syn: bool) {
        let quiet = syn && self.awaiting.swap(false, Ordering::AcqRel) && !self.bell.answered();
        if !quiet {
            self.bell.ring();
        }
    }

    /// The client is gone: it no longer owes an answer.
    pub fn clear(&self) {
        if self.awaiting.swap(false, Ordering::AcqRel) && self.bell.answered() {
            self.bell.ring();
        }
    }

    /// The doorbell.
    pub fn bell(&self) -> &Doorbell {
        &self.bell
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_last_answer_rings() {
        let bell = Doorbell::new();
        let (a, b) = (
            SyncFlag::new(Arc::clone(&bell)),
            SyncFlag::new(Arc::clone(&bell)),
        );
        a.sent();
        b.sent();
        a.sent(); // a second perception before an answer counts once
        a.passed_on(true);
        assert!(!*bell.rung.lock().unwrap());
        b.passed_on(false); // commands without syn ring
        assert!(*bell.rung.lock().unwrap());
        bell.wait(Duration::ZERO);
        assert!(!*bell.rung.lock().unwrap());
        b.passed_on(true);
        assert!(*bell.rung.lock().unwrap());
        bell.wait(Duration::ZERO);
        // A syn with nothing awaited rings; a client gone with an answer owed rings when last.
        a.passed_on(true);
        assert!(*bell.rung.lock().unwrap());
        bell.wait(Duration::ZERO);
        a.sent();
        b.sent();
        b.clear();
        assert!(!*bell.rung.lock().unwrap());
        a.passed_on(true);
        assert!(*bell.rung.lock().unwrap());
        assert_eq!(bell.outstanding.load(Ordering::Acquire), 0);
    }
}
