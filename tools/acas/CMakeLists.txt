# the acas CLI
