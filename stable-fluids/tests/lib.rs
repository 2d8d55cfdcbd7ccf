//! Verification suite of `waterfall-stable-fluids`: one module per area.
mod suite;
