//! flpec-control: the pressure-based iterative controller (placeholder; see issue 4).
#![no_std]
#![warn(missing_docs)]
