//! Order reduction in n dimensions (to be written).
