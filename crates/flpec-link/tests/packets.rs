//! Every field of both datagrams at its offset, and every rejection.

use flpec_link::*;

fn sample() -> Sample {
    Sample {
        flags: FLAG_LAST,
        seq: 0x0102_0304_0506_0708,
        t_s: 1.25e-4,
        pc_pa: 101_325.0,
        pe_pa: -0.0,
        pp_pa: f64::NAN,
        ps_pa: 6.2e5,
    }
}

#[test]
fn sample_fields_sit_at_their_offsets_little_endian() {
    let b = sample().encode();
    assert_eq!(b.len(), SAMPLE_LEN);
    assert_eq!(&b[0..4], b"FLPS");
    assert_eq!(&b[4..6], &[1, 0]);
    assert_eq!(&b[6..8], &[1, 0]);
    assert_eq!(&b[8..16], &[8, 7, 6, 5, 4, 3, 2, 1]);
    let s = sample();
    for (i, x) in [s.t_s, s.pc_pa, s.pe_pa, s.pp_pa, s.ps_pa]
        .iter()
        .enumerate()
    {
        assert_eq!(&b[16 + 8 * i..24 + 8 * i], &x.to_le_bytes(), "field {i}");
    }
}

#[test]
fn sample_round_trips_bit_for_bit() {
    let s = sample();
    let back = Sample::decode(&s.encode()).unwrap();
    assert!(back.is_last());
    assert_eq!(back.seq, s.seq);
    for (a, b) in [
        (back.t_s, s.t_s),
        (back.pc_pa, s.pc_pa),
        (back.pe_pa, s.pe_pa),
        (back.pp_pa, s.pp_pa),
        (back.ps_pa, s.ps_pa),
    ] {
        assert_eq!(a.to_bits(), b.to_bits());
    }
    let not_last = Sample { flags: 0, ..s };
    assert!(!Sample::decode(&not_last.encode()).unwrap().is_last());
}

#[test]
fn command_fields_sit_at_their_offsets() {
    let c = Command {
        flags: 0x0203,
        seq: 42,
        injector_open: true,
        exhaust_open: false,
        spark: true,
    };
    let b = c.encode();
    assert_eq!(b.len(), COMMAND_LEN);
    assert_eq!(&b[0..4], b"FLPC");
    assert_eq!(&b[4..6], &[1, 0]);
    assert_eq!(&b[6..8], &[3, 2]);
    assert_eq!(&b[8..16], &42u64.to_le_bytes());
    assert_eq!(&b[16..19], &[1, 0, 1]);
    assert_eq!(&b[19..24], &[0; 5]);
    assert_eq!(Command::decode(&b).unwrap(), c);
    for (i, field) in [16, 17, 18].into_iter().enumerate() {
        let mut one = [0u8; 3];
        one[i] = 1;
        let c = Command {
            flags: 0,
            seq: 1,
            injector_open: one[0] == 1,
            exhaust_open: one[1] == 1,
            spark: one[2] == 1,
        };
        let b = c.encode();
        assert_eq!(b[field], 1);
        assert_eq!(Command::decode(&b).unwrap(), c);
    }
}

#[test]
fn hello_is_seq_max_with_everything_off() {
    let h = Command::hello();
    assert!(h.is_hello());
    let b = h.encode();
    assert_eq!(&b[8..16], &[0xFF; 8]);
    assert!(Command::decode(&b).unwrap().is_hello());
    assert!(!Command { seq: 0, ..h }.is_hello());
}

#[test]
fn wrong_lengths_are_rejected() {
    let s = sample().encode();
    let c = Command::hello().encode();
    for n in [0, 1, 23, 25, 55, 57] {
        let mut v = [0u8; 64];
        v[..s.len()].copy_from_slice(&s);
        assert_eq!(
            Sample::decode(&v[..n]),
            Err(LinkError::Length {
                expected: SAMPLE_LEN,
                got: n
            })
        );
        v[..c.len()].copy_from_slice(&c);
        assert_eq!(
            Command::decode(&v[..n]),
            Err(LinkError::Length {
                expected: COMMAND_LEN,
                got: n
            })
        );
    }
}

#[test]
fn wrong_magic_and_version_are_rejected() {
    let mut s = sample().encode();
    s[0] ^= 0x20;
    assert!(matches!(
        Sample::decode(&s),
        Err(LinkError::Magic {
            expected: SAMPLE_MAGIC,
            ..
        })
    ));
    let mut c = Command::hello().encode();
    c[3] = b'S';
    assert!(matches!(Command::decode(&c), Err(LinkError::Magic { .. })));
    // A sample's magic on a command-length datagram, and the reverse.
    let mut swapped = Command::hello().encode();
    swapped[0..4].copy_from_slice(b"FLPS");
    assert!(matches!(
        Command::decode(&swapped),
        Err(LinkError::Magic {
            got: SAMPLE_MAGIC,
            ..
        })
    ));
    let mut s = sample().encode();
    s[4] = 2;
    assert_eq!(Sample::decode(&s), Err(LinkError::Version { got: 2 }));
    let mut c = Command::hello().encode();
    c[5] = 1;
    assert_eq!(Command::decode(&c), Err(LinkError::Version { got: 257 }));
}

#[test]
fn non_boolean_bytes_and_padding_are_rejected() {
    for (at, field) in [(16, "injector_open"), (17, "exhaust_open"), (18, "spark")] {
        let mut c = Command::hello().encode();
        c[at] = 2;
        assert_eq!(
            Command::decode(&c),
            Err(LinkError::Boolean { field, value: 2 })
        );
    }
    for at in 19..24 {
        let mut c = Command::hello().encode();
        c[at] = 1;
        assert_eq!(Command::decode(&c), Err(LinkError::Padding), "byte {at}");
    }
}

#[test]
fn errors_say_what_was_wrong() {
    let text = LinkError::Length {
        expected: 24,
        got: 3,
    }
    .to_string();
    assert_eq!(text, "length 3 bytes, expected 24");
    assert_eq!(
        LinkError::Magic {
            expected: COMMAND_MAGIC,
            got: 0
        }
        .to_string(),
        "magic 0x00000000, expected 0x43504C46"
    );
}
