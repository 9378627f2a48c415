"""Editor support: the ``lilo lsp`` language server (needs pygls, the ``lsp`` extra)."""
