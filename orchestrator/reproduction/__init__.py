"""The paper's reproduction (docs/reproduction.md, `encdyn reproduce`): its numbers and the model
facts (facts), its claims (claims, measured per figure in fig4 ... fig9 over the shared helpers
of measure and cells) and the document written from them (document)."""
