//! Synchronized distributed set-based observer and formation controller (TDMA)
