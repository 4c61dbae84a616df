//! Layer 6: the robust controller and tracking bounds.
