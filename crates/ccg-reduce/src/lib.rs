//! Sound order reduction of CCGs, adaptive enclosing polygons and the compact broadcast message
