"""Physical components: one module per component validates its parameters and derives the
numbers its template partial needs (seed chapter 3; guide, section 2)."""
