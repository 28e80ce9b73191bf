//! Trainer commands a monitor sends (§6.2): being written.
