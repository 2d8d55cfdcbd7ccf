//! The `waterfall` command.
fn main() {}
