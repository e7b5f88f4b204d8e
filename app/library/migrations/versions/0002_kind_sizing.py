"""Sized results in the library: ``kind`` ("design" / "sized") and ``sizing`` (the
optimiser's options and history, JSON) on every version, and an index on the creation
time (the Library page lists newest first).  Rows saved under 0001 become kind "design"
with no sizing.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-21
"""
from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("library_versions") as batch:
        batch.add_column(sa.Column("kind", sa.String(16), nullable=False, server_default="design"))
        batch.add_column(sa.Column("sizing", sa.JSON, nullable=True))
    op.create_index("ix_library_versions_created", "library_versions", ["created"])


def downgrade() -> None:
    op.drop_index("ix_library_versions_created", table_name="library_versions")
    with op.batch_alter_table("library_versions") as batch:
        batch.drop_column("sizing")
        batch.drop_column("kind")
