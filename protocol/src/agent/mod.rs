//! Agent messages (port 3100): being written.
