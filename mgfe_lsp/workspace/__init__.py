"""The workspace: its root and safe access to the files scenes name (`files`), the scenes a
run collects (`collect`), include resolution and the include graph (`includes`), configuration
discovery (`config`) and the file loader (`loader`)."""
