//! The observer variants' names: one spelling written (`Display`, the
//! label), read back by `FromStr` with the long names as aliases.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{UnknownVariant, Variant};

#[test]
fn names_round_trip_and_aliases_are_read() {
    for v in Variant::ALL {
        assert_eq!(v.to_string(), v.label());
        assert_eq!(v.label().parse::<Variant>(), Ok(v));
        assert_eq!(v.label().to_uppercase().parse::<Variant>(), Ok(v));
    }
    for (text, v) in [
        (" constrained_zonotope ", Variant::ConstrainedZonotope),
        ("Constrained-Zonotope", Variant::ConstrainedZonotope),
        ("non_cooperative", Variant::NonCooperative),
        ("non-cooperative", Variant::NonCooperative),
        ("noncooperative", Variant::NonCooperative),
    ] {
        assert_eq!(text.parse::<Variant>(), Ok(v), "{text}");
    }
    let e = "kalman".parse::<Variant>().unwrap_err();
    assert_eq!(e, UnknownVariant("kalman".into()));
    assert!(e.to_string().contains("ccg, cz or noncoop"), "{e}");
}
