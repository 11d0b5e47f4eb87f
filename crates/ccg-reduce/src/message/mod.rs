//! The bandwidth-limited broadcast message of [RS, Sec. 2.5.2]: a polygon of
//! `m = 2n_transmit − 2` sides as `6n_transmit − 4` numbers.
//!
//! \[RS\] lists the transmitted set as "matrices `G ∈ ℝ^{2×2n}`, `c ∈ ℝ²`,
//! `A ∈ ℝ^{2(n−1)×2}`, and `b ∈ ℝ^{2(n−1)}`", and counts `6n − 4` numbers. The
//! four listed sizes add up to `10n − 4`, so the listing is not literal; the count
//! is met exactly by the **H-representation** of the reduced polygon
//! `X^send = ord_red(C^i X, n)` (`docs/results.md`, interpretation 6):
//!
//! * `2m = 4n − 4` numbers: the unit normals `n_k` (the paper's "`A ∈ ℝ^{2(n−1)×2}`"),
//! * `m = 2n − 2` numbers: the offsets `o_k` (the paper's "`b`"),
//! * `2` numbers: the centre `c`, which is also the synchronized point estimate
//!   `p̂ = centre(X^send)` of [RS, Alg. 1] at the sender and every receiver.
//!
//! The receiver rebuilds `P = {x : n_kᵀ(x − c) ≤ o_k}` and its constrained
//! zonotope with [Scott16, Thm. 1] ([`Polygon::to_ccg`](crate::planar::Polygon::to_ccg): `G ∈ ℝ^{2×2n}`, the
//! paper's `G`).
//!
//! # Byte layout (version 1, little-endian)
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 1 | magic byte `0xCC` ([`MAGIC`]) |
//! | 1 | 1 | version, `1` ([`VERSION`]) |
//! | 2 | 1 | precision: bytes per number, `8` (f64) or `4` (f32) |
//! | 3 | 1 | reserved, `0` |
//! | 4 | 2 | number of sides `m`, `u16`, `3 ≤ m` |
//! | 6 | 2w | centre `c_x, c_y` |
//! | 6 + 2w | 2mw | normals `n_{0,x}, n_{0,y}, n_{1,x}, …` (counter-clockwise) |
//! | 6 + (2m+2)w | mw | offsets `o_0, …, o_{m−1}` |
//! | 6 + (3m+2)w | 4 | CRC-32 (IEEE 802.3) of all preceding bytes, `u32` |
//!
//! with `w = 8` or `4` bytes per IEEE-754 number. The header and checksum take
//! [`FRAME_BYTES`] = 10 bytes; the payload is `(6n − 4)·w` bytes.
//!
//! # Size and rate (one message every 0.5 s, as in \[RS\])
//!
//! | `n_transmit` | sides | numbers | precision | payload | message | bits/message | bit/s |
//! |---|---|---|---|---|---|---|---|
//! | 4 | 6 | 20 | f64 | 160 B | 170 B | 1360 | 2720 |
//! | 4 | 6 | 20 | f32 | 80 B | 90 B | 720 | 1440 |
//!
//! (payload alone: 1280 / 640 bits, i.e. 2560 / 1280 bit/s), within the
//! 40–15 000 bit/s of the acoustic modems quoted in \[RS\]. See
//! [`message_bits`] and [`bits_per_second`].
//!
//! # Outward rounding in f32
//! The f32 form must still contain the sent polygon `P`, and sender and
//! receivers must hold the *same* centre. The encoder therefore
//! 1. rounds the centre to the nearest f32, `c̃`, **before** anything else; the
//!    sender adopts the decoded polygon (whose centre is `c̃`) as `X^send`;
//! 2. rounds each normal to the nearest f32 pair `ñ_k` (any direction near the
//!    original is fine, and `‖ñ_k‖ = 1 ± 10⁻⁷`);
//! 3. recomputes each offset as a certified upper bound of the support of the
//!    **original** polygon in the rounded direction,
//!    `õ_k ≥ max_{x ∈ P} ñ_kᵀ(x − c̃)` ([`Polygon::support`](crate::planar::Polygon::support) by weak duality,
//!    every rounding bounded), and rounds it **up** to f32.
//!
//! Hence `P ⊆ P̃ = {x : ñ_kᵀ(x − c̃) ≤ õ_k}` exactly. If the f32 form cannot hold
//! the polygon (a value beyond the f32 range, or a rounded normal that would
//! make the polygon unbounded), [`encode`](fn@encode) falls back to f64, which the header
//! announces. The f64 form is lossless (`decode(encode(P)) == P`).
//!
//! # Errors
//! [`decode`](fn@decode) never panics; a truncated, padded, corrupted (checksum) or
//! ill-formed message is a [`MessageError`](crate::MessageError).
//!
//! # Layout of the code
//! * `layout`: the constants of the byte layout, [`Precision`], the message
//!   sizes and the CRC-32;
//! * `encode`: [`encode`](fn@encode) and the outward rounding to f32;
//! * `decode`: [`decode`](fn@decode), which checks everything and never panics.

mod decode;
mod encode;
mod layout;

pub use decode::decode;
pub use encode::encode;
pub use layout::{
    CHECKSUM_BYTES, FRAME_BYTES, HEADER_BYTES, MAGIC, Precision, VERSION, bits_per_second,
    message_bits, message_bytes, numbers_per_message, sides_per_message,
};
