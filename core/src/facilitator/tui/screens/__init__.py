"""Screens of the teaching app: picker, set-up, Demonstrate, Teach, Watch, help and dialogs."""
