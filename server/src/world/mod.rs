//! The physics world (rapier3d, no I/O). Work in progress.
