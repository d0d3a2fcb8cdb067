"""Development tools for GL Lighting (not shipped in the extension zip)."""
