"""The workspace: its root and safe access to the files scenes name (`files`)."""
