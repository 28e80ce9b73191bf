//! The monitor stream (port 3200, §6.1): being written.
