//! Measurement sets of [RS, Sec. 2.1.3] and [RS, eqs. (19)–(20)].
