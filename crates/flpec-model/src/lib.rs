//! flpec-model: the FLPEC plant (placeholder; see issue 3).
#![warn(missing_docs)]
