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
//! | 4 | 6 | 20 | compact | 32 B | 37 B | 296 | 592 |
//!
//! (f64 and f32 payload alone: 1280 / 640 bits, i.e. 2560 / 1280 bit/s), within the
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
//! # The compact form
//! For acoustic links, where a modem carries a few tens of bytes per message,
//! [`Precision::Compact`] writes the same `6n − 4` numbers in 4 bytes per
//! side plus 13:
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 1 | magic byte `0xCC` |
//! | 1 | 1 | version, `1` |
//! | 2 | 1 | precision, `2` (compact) |
//! | 3 | 1 | number of sides `m`, `u8`, `3 ≤ m ≤ 255` |
//! | 4 | 1 | offset exponent `e`, `i8` |
//! | 5 | 8 | centre `c̃_x, c̃_y`, f32 |
//! | 13 | 2m | normals as integer pairs `(a_k, b_k)`, two `i8` each |
//! | 13 + 2m | 2m | offsets as counts `q_k`, `u16` each |
//!
//! and **no checksum**: a compact message must travel inside an
//! authenticated envelope (a message authentication tag over it), which
//! detects corruption as well as forgery. The receiver rebuilds
//!
//! ```math
//! \tilde n_k = \big(a_k/h_k,\; b_k/h_k\big),\quad h_k = \sqrt{a_k^2 + b_k^2},
//! \qquad \tilde o_k = q_k\, 2^{e},
//! \qquad \tilde P = \{x : \tilde n_k^\top (x - \tilde c) \le \tilde o_k\}.
//! ```
//!
//! `a² + b²` and `q·2^e` are exact, and IEEE-754 square root and division
//! are correctly rounded, so every machine rebuilds `P̃` bit for bit; `ñ_k`
//! has unit norm within a few `ε`. The encoder
//! 1. rounds the centre to the nearest f32, `c̃` (the sender adopts the
//!    decoded polygon, as in f32);
//! 2. replaces each normal by the integer pair with `max(|a|, |b|) = 127`
//!    nearest in direction (within `0.5/127` rad, about 0.23°);
//! 3. bounds the support of the **original** polygon in each decoded
//!    direction about `c̃`, as for f32, raises a negative bound to 0, takes
//!    the smallest `e ∈ [−128, 127]` for which the largest bound fits
//!    `65535·2^e`, and rounds every bound **up** to a multiple of `2^e`
//!    (relative resolution `2⁻¹⁵` of the largest offset).
//!
//! Hence `P ⊆ P̃` exactly, as for f32; the cost is the slightly rotated
//! sides (measured in `docs/frame.md`). When the compact form cannot hold
//! the polygon (more than 255 sides, a centre beyond f32, offsets beyond
//! `65535·2¹²⁷`, or rotated normals that leave `P̃` unbounded) the encoder
//! writes f32, or f64, and the header says so.
//!
//! # Errors
//! [`decode`](fn@decode) never panics; a truncated, padded, corrupted (checksum) or
//! ill-formed message is a [`MessageError`](crate::MessageError).
//!
//! # Layout of the code
//! * `layout`: the constants of the byte layout, [`Precision`], the message
//!   sizes and the CRC-32;
//! * `encode`: [`encode`](fn@encode) and the outward rounding to f32;
//! * `compact`: the compact form, its outward rounding and its reader;
//! * `decode`: [`decode`](fn@decode), which checks everything and never panics.

mod compact;
mod decode;
mod encode;
mod layout;

pub use decode::decode;
pub use encode::encode;
pub use layout::{
    CHECKSUM_BYTES, COMPACT_FIXED_BYTES, COMPACT_HEADER_BYTES, COMPACT_MAX_SIDES, FRAME_BYTES,
    HEADER_BYTES, MAGIC, Precision, VERSION, bits_per_second, encoded_len, message_bits,
    message_bytes, numbers_per_message, sides_per_message,
};
