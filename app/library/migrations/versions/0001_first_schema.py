"""The first schema of the design library: named designs and their versions.

Revision ID: 0001
Revises:
Create Date: 2026-12-21
"""
from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "library_designs",
        sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
        sa.Column("name", sa.String(120), nullable=False),
        sa.Column("created", sa.DateTime(timezone=True), nullable=False),
        sa.UniqueConstraint("name", name="uq_library_designs_name"),
    )
    op.create_table(
        "library_versions",
        sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
        sa.Column("design_id", sa.Integer,
                  sa.ForeignKey("library_designs.id", ondelete="CASCADE", name="fk_library_versions_design"),
                  nullable=False),
        sa.Column("version", sa.Integer, nullable=False),
        sa.Column("notes", sa.Text, nullable=False),
        sa.Column("tags", sa.Text, nullable=False),
        sa.Column("created", sa.DateTime(timezone=True), nullable=False),
        sa.Column("summary", sa.JSON, nullable=False),
        sa.Column("design", sa.JSON, nullable=False),
        sa.UniqueConstraint("design_id", "version", name="uq_library_versions_design_version"),
    )


def downgrade() -> None:
    op.drop_table("library_versions")
    op.drop_table("library_designs")
