//! Library side of the `waterfall` command: scenes, runs and outputs.
