#![no_std]
//! # flpec-link: the plant-controller link of `flpec serve` / `flpec control`
//!
//! Two datagrams, one per UDP packet, every integer and float little-endian (the layout is a
//! contract: clients outside this repository, a firmware or a C program, are written against
//! it; `docs/HIL.md` draws it). This crate is `#![no_std]` with no dependency, so a board can
//! reuse it as it is.
//!
//! ```text
//! sample, plant -> controller, 56 bytes        command, controller -> plant, 24 bytes
//! off size field                               off size field
//!   0   4  magic   u32 = 0x53504C46 "FLPS"       0   4  magic  u32 = 0x43504C46 "FLPC"
//!   4   2  version u16 = 1                       4   2  version u16 = 1
//!   6   2  flags   u16 (bit 0: last sample)      6   2  flags  u16 (none defined: ignored)
//!   8   8  seq     u64 (sample index k)          8   8  seq    u64 (the k it answers;
//!  16   8  t_s     f64 [s]                                          u64::MAX: hello)
//!  24   8  pc_pa   f64 [Pa]                     16   1  injector_open u8 (0 or 1)
//!  32   8  pe_pa   f64 [Pa]                     17   1  exhaust_open  u8 (0 or 1)
//!  40   8  pp_pa   f64 [Pa]                     18   1  spark         u8 (0 or 1)
//!  48   8  ps_pa   f64 [Pa] (NaN: no reading)   19   5  zero
//! ```
//!
//! Decoding is strict: a datagram of another length, magic or version, a boolean byte other
//! than 0 or 1, or a non-zero padding byte is rejected with a [`LinkError`] naming what was
//! wrong (the plant counts it and drops it; it is never applied).
//!
//! ```
//! use flpec_link::{Command, Sample, COMMAND_LEN};
//! let s = Sample { flags: 0, seq: 7, t_s: 7e-4, pc_pa: 1e5, pe_pa: 1e5, pp_pa: 1e5, ps_pa: f64::NAN };
//! let bytes = s.encode();
//! assert_eq!(&bytes[..4], b"FLPS");
//! let back = Sample::decode(&bytes).unwrap();
//! assert_eq!(back.seq, 7);
//! assert!(back.ps_pa.is_nan());
//! let c = Command { flags: 0, seq: 7, injector_open: true, exhaust_open: false, spark: false };
//! assert_eq!(Command::decode(&c.encode()).unwrap(), c);
//! assert_eq!(Command::hello().encode().len(), COMMAND_LEN);
//! ```
#![warn(missing_docs)]

use core::fmt;

/// `magic` of a sample: the bytes `"FLPS"` in memory order.
pub const SAMPLE_MAGIC: u32 = 0x5350_4C46;
/// `magic` of a command: the bytes `"FLPC"` in memory order.
pub const COMMAND_MAGIC: u32 = 0x4350_4C46;
/// The protocol version both datagrams carry.
pub const VERSION: u16 = 1;
/// Length of a sample datagram \[bytes\].
pub const SAMPLE_LEN: usize = 56;
/// Length of a command datagram \[bytes\].
pub const COMMAND_LEN: usize = 24;
/// The `seq` of the hello command a controller announces itself with.
pub const HELLO_SEQ: u64 = u64::MAX;
/// Sample `flags` bit 0: this is the last sample of the run (answer it, then stop).
pub const FLAG_LAST: u16 = 1;

/// Why a datagram was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinkError {
    /// Not the datagram's length.
    Length {
        /// The length a datagram of this kind has \[bytes\].
        expected: usize,
        /// The length received \[bytes\].
        got: usize,
    },
    /// Not this datagram's magic number.
    Magic {
        /// The magic expected.
        expected: u32,
        /// The magic received.
        got: u32,
    },
    /// Not protocol version [`VERSION`].
    Version {
        /// The version received.
        got: u16,
    },
    /// A command's boolean byte is neither 0 nor 1.
    Boolean {
        /// `injector_open`, `exhaust_open` or `spark`.
        field: &'static str,
        /// The byte received.
        value: u8,
    },
    /// A command's padding (bytes 19 to 23) is not zero.
    Padding,
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            LinkError::Length { expected, got } => {
                write!(f, "length {got} bytes, expected {expected}")
            }
            LinkError::Magic { expected, got } => {
                write!(f, "magic 0x{got:08X}, expected 0x{expected:08X}")
            }
            LinkError::Version { got } => write!(f, "version {got}, expected {VERSION}"),
            LinkError::Boolean { field, value } => write!(f, "{field} = {value}, expected 0 or 1"),
            LinkError::Padding => write!(f, "bytes 19-23 not zero"),
        }
    }
}

impl core::error::Error for LinkError {}

/// One sensor sample, plant to controller: the fields of `flpec_control::Sample` with the
/// sample index. Pressures are absolute; NaN stands for a missing reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Bit 0 ([`FLAG_LAST`]): the last sample of the run; other bits are reserved (sent 0).
    pub flags: u16,
    /// The sample index `k`, from 0.
    pub seq: u64,
    /// Sample time `t_k` \[s\] (simulated time: `k dt`).
    pub t_s: f64,
    /// `P_c`, combustion chamber pressure \[Pa\].
    pub pc_pa: f64,
    /// `P_e`, expansion chamber pressure \[Pa\].
    pub pe_pa: f64,
    /// `P_p`, pump chamber pressure \[Pa\].
    pub pp_pa: f64,
    /// `P_s`, reservoir pressure \[Pa\]; NaN without a reservoir sensor.
    pub ps_pa: f64,
}

/// The commands answering one sample, controller to plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Command {
    /// No bit is defined in version 1: sent 0, ignored on receipt.
    pub flags: u16,
    /// The sample index it answers; [`HELLO_SEQ`] for the hello.
    pub seq: u64,
    /// Injector solenoid energised.
    pub injector_open: bool,
    /// Exhaust solenoid energised.
    pub exhaust_open: bool,
    /// Spark pulse.
    pub spark: bool,
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    let mut x = [0u8; 8];
    x.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(x)
}

/// Check length, magic and version (every caller passes the length it then indexes within).
fn header(b: &[u8], len: usize, magic: u32) -> Result<(), LinkError> {
    if b.len() != len {
        return Err(LinkError::Length {
            expected: len,
            got: b.len(),
        });
    }
    let got = u32_at(b, 0);
    if got != magic {
        return Err(LinkError::Magic {
            expected: magic,
            got,
        });
    }
    let version = u16_at(b, 4);
    if version != VERSION {
        return Err(LinkError::Version { got: version });
    }
    Ok(())
}

impl Sample {
    /// Whether this is the last sample of the run ([`FLAG_LAST`]).
    pub fn is_last(&self) -> bool {
        self.flags & FLAG_LAST != 0
    }

    /// The 56-byte datagram.
    pub fn encode(&self) -> [u8; SAMPLE_LEN] {
        let mut b = [0u8; SAMPLE_LEN];
        b[0..4].copy_from_slice(&SAMPLE_MAGIC.to_le_bytes());
        b[4..6].copy_from_slice(&VERSION.to_le_bytes());
        b[6..8].copy_from_slice(&self.flags.to_le_bytes());
        b[8..16].copy_from_slice(&self.seq.to_le_bytes());
        for (i, x) in [self.t_s, self.pc_pa, self.pe_pa, self.pp_pa, self.ps_pa]
            .iter()
            .enumerate()
        {
            b[16 + 8 * i..24 + 8 * i].copy_from_slice(&x.to_le_bytes());
        }
        b
    }

    /// Read a sample datagram (every bit of the floats kept, NaN payloads included).
    pub fn decode(b: &[u8]) -> Result<Sample, LinkError> {
        header(b, SAMPLE_LEN, SAMPLE_MAGIC)?;
        let f = |i: usize| f64::from_bits(u64_at(b, 16 + 8 * i));
        Ok(Sample {
            flags: u16_at(b, 6),
            seq: u64_at(b, 8),
            t_s: f(0),
            pc_pa: f(1),
            pe_pa: f(2),
            pp_pa: f(3),
            ps_pa: f(4),
        })
    }
}

impl Command {
    /// The hello a controller sends first: `seq` = [`HELLO_SEQ`], every command off.
    pub const fn hello() -> Command {
        Command {
            flags: 0,
            seq: HELLO_SEQ,
            injector_open: false,
            exhaust_open: false,
            spark: false,
        }
    }

    /// Whether this is a hello.
    pub fn is_hello(&self) -> bool {
        self.seq == HELLO_SEQ
    }

    /// The 24-byte datagram.
    pub fn encode(&self) -> [u8; COMMAND_LEN] {
        let mut b = [0u8; COMMAND_LEN];
        b[0..4].copy_from_slice(&COMMAND_MAGIC.to_le_bytes());
        b[4..6].copy_from_slice(&VERSION.to_le_bytes());
        b[6..8].copy_from_slice(&self.flags.to_le_bytes());
        b[8..16].copy_from_slice(&self.seq.to_le_bytes());
        b[16] = u8::from(self.injector_open);
        b[17] = u8::from(self.exhaust_open);
        b[18] = u8::from(self.spark);
        b
    }

    /// Read a command datagram.
    pub fn decode(b: &[u8]) -> Result<Command, LinkError> {
        header(b, COMMAND_LEN, COMMAND_MAGIC)?;
        let flag = |at: usize, field: &'static str| match b[at] {
            0 => Ok(false),
            1 => Ok(true),
            value => Err(LinkError::Boolean { field, value }),
        };
        let injector_open = flag(16, "injector_open")?;
        let exhaust_open = flag(17, "exhaust_open")?;
        let spark = flag(18, "spark")?;
        if b[19..24].iter().any(|&x| x != 0) {
            return Err(LinkError::Padding);
        }
        Ok(Command {
            flags: u16_at(b, 6),
            seq: u64_at(b, 8),
            injector_open,
            exhaust_open,
            spark,
        })
    }
}
