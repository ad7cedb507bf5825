//! Figures of the paper drawn from a finished run (placeholder).
