//! Deck plans as SVG.
